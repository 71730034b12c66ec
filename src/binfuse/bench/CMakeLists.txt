# Benchmark protocols that run the whole pipeline over a work folder (SPEC §9, §12): simulate,
# train, test and report. Above eval (the per-scene protocols) and report (results.md / .json).
binfuse_module(NAME bench DEPS binfuse::core binfuse::io binfuse::sim binfuse::stereo binfuse::fusion binfuse::eval
               binfuse::report nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
