# The fusion core's tests link binfuse::fusion_core alone: they prove that the core builds and runs
# without the scene readers, stereo and geometry (src/binfuse/fusion/CMakeLists.txt).
set(fusion_core_tests gated_mesh_test.cpp incidence_test.cpp integrator_test.cpp marching_cubes_test.cpp
    psdf_test.cpp sparse_grid_test.cpp tsdf_test.cpp volume_file_test.cpp volume_parameters_test.cpp)
binfuse_test_dir(MODULE fusion LABEL unit DEPS binfuse::fusion_core ONLY ${fusion_core_tests})
binfuse_test_dir(MODULE fusion LABEL unit DEPS binfuse::fusion EXCLUDE ${fusion_core_tests})
