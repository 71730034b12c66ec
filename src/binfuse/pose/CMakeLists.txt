# 6D pose estimation (SPEC §10): PPF model and detector, point-to-plane ICP, ADD / ADD-S.
binfuse_module(NAME pose DEPS binfuse::core binfuse::geometry binfuse::io TBB::tbb)
