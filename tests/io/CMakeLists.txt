binfuse_test_dir(MODULE io LABEL unit DEPS binfuse::io)
