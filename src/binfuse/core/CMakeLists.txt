binfuse_module(NAME core DEPS Eigen3::Eigen binfuse_opencv TBB::tbb spdlog::spdlog fmt::fmt)
