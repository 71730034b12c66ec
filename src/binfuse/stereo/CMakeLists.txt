binfuse_module(NAME stereo DEPS binfuse::core TBB::tbb nlohmann_json::nlohmann_json)
