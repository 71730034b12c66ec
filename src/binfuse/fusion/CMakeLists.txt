binfuse_module(NAME fusion DEPS binfuse::core TBB::tbb)
