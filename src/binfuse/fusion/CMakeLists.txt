binfuse_module(NAME fusion DEPS binfuse::core binfuse::io binfuse::stereo binfuse::geometry TBB::tbb)
