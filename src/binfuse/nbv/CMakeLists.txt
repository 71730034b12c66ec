# Next-best-view (issue 15): view utility from the PSDF's posterior, the match model, greedy planning.
binfuse_module(NAME nbv DEPS binfuse::core binfuse::io binfuse::fusion binfuse::sim nlohmann_json::nlohmann_json TBB::tbb)
