binfuse_test_dir(MODULE stereo LABEL unit DEPS binfuse::stereo)
