find_package(benchmark REQUIRED)

# `make bench` builds the target `benchmarks` (all bench executables); they are not part of `all`,
# so `make test` does not spend time compiling them.
add_custom_target(benchmarks)

# next-best-view (issue 15): choosing among the 88 dome candidates with a 0.5 mm full-bin PSDF.
if(TARGET binfuse_nbv)
  add_executable(bench_nbv EXCLUDE_FROM_ALL nbv_bench.cpp)
  target_link_libraries(bench_nbv PRIVATE binfuse::nbv binfuse::sim benchmark::benchmark)
  binfuse_set_compiler_options(bench_nbv)
  add_dependencies(benchmarks bench_nbv)
endif()

# fusion (issue 2): binfuse TSDF vs Open3D VoxelBlockGrid / ScalableTSDFVolume.
if(TARGET binfuse_peer_open3d)
  add_executable(bench_fusion EXCLUDE_FROM_ALL fusion_bench.cpp)
  target_link_libraries(bench_fusion PRIVATE binfuse::fusion binfuse::io binfuse_peer_open3d benchmark::benchmark)
  target_compile_definitions(bench_fusion PRIVATE BINFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  binfuse_set_compiler_options(bench_fusion)
  add_dependencies(benchmarks bench_fusion)
endif()

# geometry (issue 5): sigma_p of a full 1280x1024 depth map; PCL's MovingLeastSquares as the peer
# when PCL is installed (libpcl-dev, scripts/install-deps.sh --bench).
if(TARGET binfuse_geometry)
  add_executable(bench_geometry EXCLUDE_FROM_ALL geometric_uncertainty_bench.cpp)
  add_dependencies(benchmarks bench_geometry)
  target_link_libraries(bench_geometry PRIVATE binfuse::geometry benchmark::benchmark)
  target_include_directories(bench_geometry PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  binfuse_set_compiler_options(bench_geometry)
  # Debian's PCLConfig loads VTK, whose targets name MPI::MPI_C: that needs C enabled and MPI found
  # first, or the configuration fails even though the bench uses no VTK.
  enable_language(C)
  find_package(MPI QUIET COMPONENTS C)
  find_package(PCL QUIET COMPONENTS common kdtree search surface)
  if(PCL_FOUND)
    target_include_directories(bench_geometry SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(bench_geometry PRIVATE ${PCL_LIBRARIES})
    target_compile_definitions(bench_geometry PRIVATE BINFUSE_HAVE_PCL=1)
  endif()
  # Fig. 5 validation (not a micro-benchmark): writes figures and tables for
  # docs/geometric-uncertainty.md; the simulator mode needs binfuse_sim.
  add_executable(validate_geometry EXCLUDE_FROM_ALL geometric_uncertainty_validation.cpp)
  add_dependencies(benchmarks validate_geometry)
  target_link_libraries(validate_geometry PRIVATE binfuse::geometry fmt::fmt binfuse_opencv_imgcodecs)
  target_include_directories(validate_geometry PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  binfuse_set_compiler_options(validate_geometry)
  if(TARGET binfuse_sim)
    target_link_libraries(validate_geometry PRIVATE binfuse::sim)
    target_compile_definitions(validate_geometry PRIVATE BINFUSE_HAVE_SIM=1)
  endif()
endif()

# stereo (issue 4): confidence of a 1280x1024 pattern pair vs OpenCV StereoSGBM on the same pair.
if(TARGET binfuse_stereo)
  add_executable(bench_stereo EXCLUDE_FROM_ALL stereo_confidence_bench.cpp)
  # geometry and the analytic scene of tests/geometry: the PSDF observation row (issue 13).
  target_link_libraries(bench_stereo PRIVATE binfuse::stereo binfuse::geometry benchmark::benchmark)
  target_include_directories(bench_stereo PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  binfuse_set_compiler_options(bench_stereo)
  add_dependencies(benchmarks bench_stereo)
endif()

# sim (issue 3): per-view simulator cost, a whole 88-view bin, rays/s against Embree's ceiling.
if(TARGET binfuse_sim)
  add_executable(bench_sim EXCLUDE_FROM_ALL simulator_bench.cpp)
  add_dependencies(benchmarks bench_sim)
  target_link_libraries(bench_sim PRIVATE binfuse::sim benchmark::benchmark)
  binfuse_set_compiler_options(bench_sim)
endif()

# pose (issue 8): PPF training and matching vs OpenCV contrib's PPF3DDetector on the same model
# and simulated bin clouds, with both detection rates (libopencv-contrib-dev, install-deps --bench).
if(TARGET binfuse_pose AND TARGET binfuse_eval AND TARGET binfuse_sim)
  add_executable(bench_pose EXCLUDE_FROM_ALL bench_pose.cpp)
  add_dependencies(benchmarks bench_pose)
  target_link_libraries(bench_pose PRIVATE binfuse::pose binfuse::eval binfuse::sim benchmark::benchmark)
  binfuse_set_compiler_options(bench_pose)
  find_package(OpenCV QUIET COMPONENTS surface_matching)
  if(OpenCV_FOUND)
    target_include_directories(bench_pose SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(bench_pose PRIVATE opencv_surface_matching)
    target_compile_definitions(bench_pose PRIVATE BINFUSE_HAVE_OPENCV_PPF=1)
  endif()
endif()

# eval (issue 7): evaluation of a full-scale-sized case (2 M truth samples, 1 M vertices), and the
# exact closest-point query against Open3D's RaycastingScene on the same points.
if(TARGET binfuse_eval)
  add_executable(bench_eval EXCLUDE_FROM_ALL surface_metrics_bench.cpp)
  add_dependencies(benchmarks bench_eval)
  target_link_libraries(bench_eval PRIVATE binfuse::eval binfuse::sim benchmark::benchmark)
  if(TARGET binfuse_peer_open3d)
    target_link_libraries(bench_eval PRIVATE binfuse_peer_open3d)
    target_compile_definitions(bench_eval PRIVATE BINFUSE_HAVE_OPEN3D_PEER=1)
  endif()
  binfuse_set_compiler_options(bench_eval)
  # Fig. 8 study (issue 13 item 5, not a micro-benchmark): every observation of the band voxels of
  # one scene, for scripts/band_observation_study.py (docs/evaluation.md).
  if(TARGET binfuse_sim)
    add_executable(study_band_observations EXCLUDE_FROM_ALL band_observation_study.cpp)
    add_dependencies(benchmarks study_band_observations)
    target_link_libraries(study_band_observations PRIVATE binfuse::eval binfuse::fusion binfuse::sim fmt::fmt)
    binfuse_set_compiler_options(study_band_observations)
  endif()
endif()

# Python binding (issue 14, Performance): the push-style integration of binfuse.TsdfVolume /
# PsdfVolume called from C++; bench/python_binding_bench.py runs it and the same calls from Python
# side by side (not a bench_* executable: scripts/bench.sh runs it through that script, which
# gives it the frames).
if(TARGET binfuse_python)
  add_executable(python_binding_bench EXCLUDE_FROM_ALL python_binding_bench.cpp)
  add_dependencies(benchmarks python_binding_bench binfuse_python)
  target_link_libraries(python_binding_bench PRIVATE binfuse::fusion binfuse::io benchmark::benchmark)
  binfuse_set_compiler_options(python_binding_bench)
endif()
