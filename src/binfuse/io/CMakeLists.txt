binfuse_module(NAME io DEPS binfuse::core nlohmann_json::nlohmann_json yaml-cpp assimp::assimp)
