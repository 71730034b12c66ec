# Dependency arrows (acyclic): core <- io_files (atomic writes) <- io <- stereo (training reads ROBI
# scenes); io <- geometry (scene_uncertainty); core, io_files <- fusion_core (grid, integrator,
# policies, marching cubes, volume files); fusion_core, io, stereo, geometry <- fusion <- eval;
# core <- sim (uses io to write); core, geometry <- pose <- eval <- report (HTML, results.md);
# eval, report, sim <- bench (the benchmark protocols over a work folder);
# fusion, sim <- nbv (next-best-view) <- eval.
foreach(module core io stereo geometry fusion sim pose nbv eval report bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
