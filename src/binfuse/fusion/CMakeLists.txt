# Two layers (issue 14 item 2):
# - fusion_core: the sparse grid, the integration engine with its TSDF / PSDF policies, the method
#   table, marching cubes, gated meshes and volume files. Arrays in, arrays out; it needs core (and
#   io_files for atomic writes), not the scene readers, stereo or geometry. Its tests link it alone.
# - fusion: the scene layer over it: observations built from ROBI scenes and stereo pairs (stereo,
#   geometry), the observation cache, SceneFusion over io's depth sequences, vertex colours.
set(fusion_core_sources gated_mesh.cpp incidence.cpp integrator.cpp marching_cubes_table.cpp method.cpp psdf.cpp
    sparse_grid.cpp tsdf.cpp volume_file.cpp volume_parameters.cpp)
binfuse_module(NAME fusion_core SOURCES ${fusion_core_sources} DEPS binfuse::core binfuse::io_files TBB::tbb)
binfuse_module(NAME fusion EXCLUDE ${fusion_core_sources}
               DEPS binfuse::fusion_core binfuse::core binfuse::io binfuse::stereo binfuse::geometry TBB::tbb)
