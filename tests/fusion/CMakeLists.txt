binfuse_test_dir(MODULE fusion LABEL unit DEPS binfuse::fusion)
