binfuse_test_dir(MODULE sim LABEL unit DEPS binfuse::sim)
