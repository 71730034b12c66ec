# Realdata tests link every module that exists (each test file uses only what it includes).
set(realdata_deps binfuse::core)
foreach(module io stereo geometry fusion sim pose eval)
  if(TARGET binfuse_${module})
    list(APPEND realdata_deps binfuse::${module})
  endif()
endforeach()
binfuse_test_dir(MODULE realdata LABEL realdata DEPS ${realdata_deps})
