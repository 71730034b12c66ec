# Every dependency is a Debian 12 package installed by scripts/install-deps.sh.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
# Image files are read and written with libpng and libtiff (src/binfuse/io/image_codec.h), not
# OpenCV's imgcodecs, whose Debian build loads about 130 more shared libraries (GDAL, GDCM, Poppler,
# HDF5, ...) at the start of every process: 0.1 s of each binfuse run.
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(nanoflann REQUIRED)
find_package(embree 3 QUIET)
find_package(Bullet QUIET)

# OpenCV's imported targets carry their include dirs as non-system; mark them SYSTEM so that
# -Werror applies to binfuse's code only.
add_library(binfuse_opencv INTERFACE)
target_include_directories(binfuse_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(binfuse_opencv INTERFACE opencv_core opencv_imgproc opencv_calib3d)
# OpenCV's codecs, for the tests and benchmarks only (an independent peer of image_codec.h).
add_library(binfuse_opencv_imgcodecs INTERFACE)
target_link_libraries(binfuse_opencv_imgcodecs INTERFACE binfuse_opencv opencv_imgcodecs)
