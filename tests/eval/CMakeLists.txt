binfuse_test_dir(MODULE eval LABEL unit DEPS binfuse::eval)
