binfuse_test_dir(MODULE core LABEL unit DEPS binfuse::core)
