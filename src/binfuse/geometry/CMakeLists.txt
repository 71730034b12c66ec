binfuse_module(NAME geometry DEPS binfuse::core binfuse::io TBB::tbb nanoflann::nanoflann nlohmann_json::nlohmann_json)
