# Evaluation (SPEC §9, §10.2): surface metrics, convergence, detection protocol.
set(eval_deps binfuse::core binfuse::io binfuse::fusion binfuse::sim binfuse::geometry binfuse::nbv TBB::tbb)
if(TARGET binfuse_pose)
  list(APPEND eval_deps binfuse::pose)
endif()
binfuse_module(NAME eval DEPS ${eval_deps})
