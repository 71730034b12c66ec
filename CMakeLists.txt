cmake_minimum_required(VERSION 3.25)
project(binfuse VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Probabilistic multi-view fusion of active stereo depth maps for bin-picking")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BINFUSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BINFUSE_BUILD_BENCH "Build the benchmarks (needs Open3D and Google Benchmark)" ON)
option(BINFUSE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BINFUSE_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; the fuzz preset, make fuzz)" OFF)
option(BINFUSE_WERROR "Warnings are errors (off only for the clang fuzz build, whose warnings differ from GCC's)" ON)
option(BINFUSE_BUILD_PYTHON "Build the binfuse Python module (pybind11, numpy; not with BINFUSE_SANITIZE)" ON)
set(BINFUSE_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding the real validation data (shared/data) beside the checkout")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(CompilerOptions)
include(Dependencies)
include(BinfuseModule)

add_subdirectory(src/binfuse)
add_subdirectory(apps/binfuse)
if(BINFUSE_BUILD_PYTHON AND NOT BINFUSE_SANITIZE)
  add_subdirectory(python)
endif()
include(WebBundle)
if(BINFUSE_BUILD_TESTS OR BINFUSE_BUILD_BENCH)
  add_subdirectory(peers)
endif()

if(BINFUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)  # replay tests (with the tests) or, in the fuzz preset, the libFuzzer harnesses
if(BINFUSE_BUILD_TESTS)
  # `cmake --build ... --target unit_tests`: only the executables of the tests labelled unit (the
  # sanitizer job of make test; ctest's label filter leaves out the integration tests not built).
  get_property(unit_test_targets GLOBAL PROPERTY BINFUSE_UNIT_TEST_TARGETS)
  add_custom_target(unit_tests)
  add_dependencies(unit_tests ${unit_test_targets})
endif()
if(BINFUSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
