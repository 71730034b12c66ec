find_package(GTest REQUIRED)
include(GoogleTest)

# Small helpers shared by the tests (paths to ../shared/data, temp folders).
add_library(binfuse_test_support INTERFACE)
target_include_directories(binfuse_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# Tests may read and write images with OpenCV's codecs: the peer the library's own are checked against.
target_link_libraries(binfuse_test_support INTERFACE binfuse_opencv_imgcodecs)
target_compile_definitions(binfuse_test_support INTERFACE
  BINFUSE_SHARED_DATA_DIR="${BINFUSE_SHARED_DIR}/data"
  BINFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BINFUSE_BINARY_PATH="$<TARGET_FILE:binfuse>")

foreach(module core io stereo geometry fusion sim pose nbv eval report bench)
  if(TARGET binfuse_${module} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(cli)
add_subdirectory(realdata)
if(TARGET binfuse_python)
  add_subdirectory(python)  # pytest over the Python module
endif()
