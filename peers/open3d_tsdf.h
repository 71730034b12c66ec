// Open3D 0.16 TSDF fusion (Debian's libopen3d-dev) on binfuse's data types: the peer that the
// realdata test and `make bench` compare binfuse against. Units are passed through unchanged (mm
// depth, mm poses, mm voxels), which Open3D supports since it never assumes metres internally
// once depth_scale = 1.
#pragma once

#include <memory>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/mesh.h"
#include "binfuse/core/pose.h"

namespace binfuse::peers {

struct Open3dTsdfConfig {
  double voxel_size_mm = 0.5;
  double truncation_mm = 1.5;
  double depth_max_mm = 1e6;
  int block_resolution = 8;  // VoxelBlockGrid block edge (binfuse's block_size)
  float weight_threshold = 1.0f;  // ExtractTriangleMesh's weight threshold (Open3D default 3)
  bool uint16_depth = false;  // VoxelBlockGrid: hand Open3D uint16 mm depth instead of float mm
};

// t::geometry::VoxelBlockGrid on the CPU ("tsdf" + "weight" float attributes, no colour).
class Open3dVoxelBlockGrid {
 public:
  Open3dVoxelBlockGrid(const Open3dTsdfConfig& config, const Camera& camera, int block_count);
  ~Open3dVoxelBlockGrid();
  void integrate(const DepthImage& depth_mm, const Pose& T_world_camera);
  Mesh extract_mesh() const;
  size_t num_blocks() const;
  size_t bytes_per_voxel() const;  // attribute bytes per voxel

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// pipelines::integration::ScalableTSDFVolume (legacy API, no colour).
class Open3dScalableTsdf {
 public:
  Open3dScalableTsdf(const Open3dTsdfConfig& config, const Camera& camera);
  ~Open3dScalableTsdf();
  void integrate(const DepthImage& depth_mm, const Pose& T_world_camera);
  Mesh extract_mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace binfuse::peers
