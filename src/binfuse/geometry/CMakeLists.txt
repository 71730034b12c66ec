binfuse_module(NAME geometry DEPS binfuse::core TBB::tbb nanoflann::nanoflann nlohmann_json::nlohmann_json)
