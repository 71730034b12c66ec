binfuse_test_dir(MODULE report LABEL unit DEPS binfuse::report)
