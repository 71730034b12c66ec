# binfuse_pick_files(<out> <glob> <only> <exclude>): the files of the current source folder that
# match <glob> (or the list <only>), without those of <exclude>, as absolute paths.
function(binfuse_pick_files out glob only exclude)
  if(only)
    list(TRANSFORM only PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/" OUTPUT_VARIABLE files)
  else()
    file(GLOB files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${glob}")
  endif()
  foreach(x ${exclude})
    list(REMOVE_ITEM files "${CMAKE_CURRENT_SOURCE_DIR}/${x}")
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()

# binfuse_module(NAME <module> DEPS <targets...> [SOURCES <files...>] [EXCLUDE <files...>])
# One static library per folder of src/binfuse/, target binfuse_<module>, alias binfuse::<module>.
# Sources are the folder's .cpp files, so adding a file needs no CMake edit. A folder that holds
# two layers (fusion: the core and the scene layer over io) names one layer's SOURCES and EXCLUDEs
# them from the other's.
function(binfuse_module)
  cmake_parse_arguments(M "" "NAME" "DEPS;SOURCES;EXCLUDE" ${ARGN})
  binfuse_pick_files(sources "*.cpp" "${M_SOURCES}" "${M_EXCLUDE}")
  if(NOT sources)
    # Header-only (or not yet written) module.
    add_library(binfuse_${M_NAME} INTERFACE)
    target_include_directories(binfuse_${M_NAME} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(binfuse_${M_NAME} INTERFACE ${M_DEPS})
    add_library(binfuse::${M_NAME} ALIAS binfuse_${M_NAME})
    return()
  endif()
  add_library(binfuse_${M_NAME} STATIC ${sources})
  add_library(binfuse::${M_NAME} ALIAS binfuse_${M_NAME})
  target_include_directories(binfuse_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(binfuse_${M_NAME} PUBLIC ${M_DEPS})
  binfuse_set_compiler_options(binfuse_${M_NAME})
endfunction()

# binfuse_test_dir(MODULE <module> LABEL <label> DEPS <targets...> [ONLY <files...>] [EXCLUDE <files...>])
# One gtest executable per test file of tests/<module>/, registered with ctest under the label;
# ONLY / EXCLUDE pick files (tests of a module's core layer link that layer alone).
function(binfuse_test_dir)
  cmake_parse_arguments(T "" "MODULE;LABEL" "DEPS;ONLY;EXCLUDE" ${ARGN})
  binfuse_pick_files(test_sources "*_test.cpp" "${T_ONLY}" "${T_EXCLUDE}")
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
    # The unit tests alone are the target unit_tests (the sanitizer job builds only those).
    if(label STREQUAL "unit")
      set_property(GLOBAL APPEND PROPERTY BINFUSE_UNIT_TEST_TARGETS ${exe})
    endif()
  endforeach()
endfunction()
