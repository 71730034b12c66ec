binfuse_test_dir(MODULE nbv LABEL unit DEPS binfuse::nbv)
