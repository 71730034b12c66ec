binfuse_test_dir(MODULE realdata LABEL realdata DEPS binfuse::core)
