# End-to-end tests of the binfuse program (they run the built executable).
binfuse_test_dir(MODULE cli LABEL integration DEPS binfuse::core binfuse::io binfuse::stereo binfuse::eval binfuse::nbv binfuse::sim binfuse::report)
get_property(cli_tests DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(t ${cli_tests})
  add_dependencies(${t} binfuse)
endforeach()
