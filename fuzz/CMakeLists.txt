# Fuzz harnesses (issue 16, docs/reliability.md): fuzz/<name>_fuzz.cpp, one reader each.
#  - Always: fuzz_replay, one executable with every harness in it (each harness's
#    LLVMFuzzerTestOneInput compiled under the name binfuse_fuzz_<name>, listed in the generated
#    fuzz_harnesses.inc), so that the tests link the libraries once, not once per harness.
#    `fuzz_replay <name> <corpus...>` runs harness <name>; every seed corpus fuzz/corpus/<name>/ is
#    a ctest of its own (FuzzReplay.<name>, label unit) in every build, so a fixed bug stays fixed.
#  - BINFUSE_FUZZ=ON (the fuzz preset, clang): <name>_fuzzer, libFuzzer + ASan + UBSan, one per
#    harness, run by `make fuzz` (scripts/fuzz.sh).
file(GLOB harnesses CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp")
set(fuzz_deps binfuse::core binfuse::io binfuse::stereo binfuse::fusion binfuse::pose binfuse::sim binfuse::nbv binfuse::eval)
if(BINFUSE_FUZZ)
  foreach(src ${harnesses})
    get_filename_component(stem ${src} NAME_WE)
    string(REGEX REPLACE "_fuzz$" "" name ${stem})
    add_executable(${name}_fuzzer ${src})
    target_link_libraries(${name}_fuzzer PRIVATE ${fuzz_deps})
    binfuse_set_compiler_options(${name}_fuzzer)
    target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  endforeach()
  return()
endif()

set(registry "")
foreach(src ${harnesses})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${stem})
  set_source_files_properties(${src} PROPERTIES COMPILE_DEFINITIONS "LLVMFuzzerTestOneInput=binfuse_fuzz_${name}")
  string(APPEND registry "BINFUSE_FUZZ_HARNESS(${name})\n")
  if(BINFUSE_BUILD_TESTS)
    add_test(NAME FuzzReplay.${name} COMMAND fuzz_replay ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(FuzzReplay.${name} PROPERTIES LABELS unit)
  endif()
endforeach()
# Rewritten only when the list of harnesses changes (file(CONFIGURE) keeps an unchanged file).
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/fuzz_harnesses.inc" CONTENT "${registry}" @ONLY)
add_executable(fuzz_replay replay_main.cpp ${harnesses})
target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fuzz_replay PRIVATE ${fuzz_deps})
binfuse_set_compiler_options(fuzz_replay)
if(BINFUSE_BUILD_TESTS)
  set_property(GLOBAL APPEND PROPERTY BINFUSE_UNIT_TEST_TARGETS fuzz_replay)  # its replays are unit tests
endif()
