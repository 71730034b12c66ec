binfuse_module(NAME report DEPS binfuse::core fmt::fmt)
