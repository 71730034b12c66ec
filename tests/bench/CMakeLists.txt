binfuse_test_dir(MODULE bench LABEL unit DEPS binfuse::bench)
