binfuse_test_dir(MODULE cli LABEL integration DEPS binfuse::core)
