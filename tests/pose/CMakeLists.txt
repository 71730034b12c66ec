# The procedural parts of the simulator (sim::make_part) serve as test models.
set(pose_test_deps binfuse::pose)
if(TARGET binfuse_sim)
  list(APPEND pose_test_deps binfuse::sim)
endif()
binfuse_test_dir(MODULE pose LABEL unit DEPS ${pose_test_deps})
