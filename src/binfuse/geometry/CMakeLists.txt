binfuse_module(NAME geometry DEPS binfuse::core TBB::tbb nanoflann::nanoflann)
