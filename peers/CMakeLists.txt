# Peer libraries that binfuse is compared against in realdata tests and benchmarks (never used by
# the library itself). Each peer is optional: its target exists only when the package is found.
find_package(Open3D QUIET GLOBAL)
if(Open3D_FOUND)
  add_library(binfuse_peer_open3d STATIC open3d_tsdf.cpp open3d_distance.cpp)
  target_include_directories(binfuse_peer_open3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(binfuse_peer_open3d PUBLIC binfuse::core PRIVATE Open3D::Open3D)
  # Open3D's headers are not clean under binfuse's warning set; the peer is built with -w only
  # for what they emit, and its own code keeps the flags.
  get_target_property(o3d_inc Open3D::Open3D INTERFACE_INCLUDE_DIRECTORIES)
  if(o3d_inc)
    target_include_directories(binfuse_peer_open3d SYSTEM PRIVATE ${o3d_inc})
  endif()
  binfuse_set_compiler_options(binfuse_peer_open3d)
endif()
