find_package(ZLIB REQUIRED)  # crc32 for the PNG chunk check before decoding (depth_png.cpp)
# PNG::PNG and TIFF::TIFF: cmake/Dependencies.cmake (image_codec.h).
# Atomic file writes and output-path checks need nothing but core: their own library, so that the
# fusion core (volume files) uses them without the readers' dependencies (YAML, assimp, zlib).
binfuse_module(NAME io_files SOURCES atomic_file.cpp DEPS binfuse::core)
binfuse_module(NAME io EXCLUDE atomic_file.cpp
               DEPS binfuse::core binfuse::io_files nlohmann_json::nlohmann_json yaml-cpp assimp::assimp ZLIB::ZLIB PNG::PNG TIFF::TIFF)
