binfuse_test_dir(MODULE geometry LABEL unit DEPS binfuse::geometry)
