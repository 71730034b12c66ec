# binfuse_module(NAME <module> DEPS <targets...>)
# One static library per folder of src/binfuse/, target binfuse_<module>, alias binfuse::<module>.
# Sources are the folder's .cpp files, so adding a file needs no CMake edit.
function(binfuse_module)
  cmake_parse_arguments(M "" "NAME" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  add_library(binfuse_${M_NAME} STATIC ${sources})
  add_library(binfuse::${M_NAME} ALIAS binfuse_${M_NAME})
  target_include_directories(binfuse_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(binfuse_${M_NAME} PUBLIC ${M_DEPS})
  binfuse_set_compiler_options(binfuse_${M_NAME})
endfunction()

# binfuse_test_dir(MODULE <module> LABEL <label> DEPS <targets...>)
# One gtest executable per test file of tests/<module>/, registered with ctest under the label.
function(binfuse_test_dir)
  cmake_parse_arguments(T "" "MODULE;LABEL" "DEPS" ${ARGN})
  file(GLOB test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
  foreach(src ${test_sources})
    get_filename_component(stem ${src} NAME_WE)
    set(exe test_${T_MODULE}_${stem})
    add_executable(${exe} ${src})
    target_link_libraries(${exe} PRIVATE ${T_DEPS} binfuse_test_support GTest::gtest GTest::gtest_main)
    binfuse_set_compiler_options(${exe})
    # Tests whose file name starts with it_ are integration tests.
    set(label ${T_LABEL})
    if(stem MATCHES "^it_")
      set(label integration)
    endif()
    gtest_discover_tests(${exe} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
endfunction()
