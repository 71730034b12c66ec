# The `binfuse` Python module (issue 14): pybind11 and numpy from Debian's packages (pybind11-dev,
# python3-numpy), built into build/<preset>/python/binfuse.cpython-*.so, used with
# PYTHONPATH=build/<preset>/python. Not built under the sanitizers (an ASan module cannot be loaded
# by a plain python3).
# Debian's interpreter is the one its python3-numpy serves; another python3 first on PATH (pyenv,
# a venv) would find no numpy. -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB binfuse_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no LTO / strip, so the module links the same objects as the CLI.
pybind11_add_module(binfuse_python MODULE NO_EXTRAS ${binfuse_python_sources})
set_target_properties(binfuse_python PROPERTIES OUTPUT_NAME binfuse
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(binfuse_python PRIVATE binfuse::eval binfuse::nbv binfuse::pose binfuse::sim binfuse::fusion binfuse::io
                      binfuse::stereo binfuse::geometry binfuse::core)
target_compile_definitions(binfuse_python PRIVATE BINFUSE_VERSION="${PROJECT_VERSION}")
binfuse_set_compiler_options(binfuse_python)
# The static libraries linked into a shared module must be position independent. -fPIC alone lets
# GCC assume that any exported function may be interposed at run time and stops it inlining them
# within their own file; binfuse never relies on interposition, so the CLI keeps -fPIE's code.
foreach(lib binfuse_core binfuse_io_files binfuse_io binfuse_stereo binfuse_geometry binfuse_fusion_core binfuse_fusion binfuse_sim binfuse_pose binfuse_nbv binfuse_eval)
  if(TARGET ${lib})
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
  endif()
endforeach()
set(BINFUSE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
