find_package(ZLIB REQUIRED)  # crc32 for the PNG chunk check before decoding (depth_png.cpp)
binfuse_module(NAME io DEPS binfuse::core nlohmann_json::nlohmann_json yaml-cpp assimp::assimp ZLIB::ZLIB)
