// Convergence of the fused signed distance (SPEC §9, the paper's Fig. 8): after each number of
// views, the mean absolute difference between the fused signed distance of the observed voxels
// in the band (|exact SDF| <= band) and the exact signed distance of their centres.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <vector>

#include "binfuse/fusion/scene_fusion.h"

namespace binfuse::eval {

// Exact signed distance (mm) of a world point: positive in front of the surface (outside).
using SignedDistanceFn = std::function<float(const Eigen::Vector3f&)>;

struct ConvergencePoint {
  size_t views = 0;
  size_t band_voxels = 0;           // observed voxels with |exact SDF| <= band
  double mean_abs_error_mm = 0.0;   // NaN when band_voxels == 0
};

// The exact signed distance of voxel centres, computed at most once per voxel and kept by block
// (block_size^3 floats per block that any measured volume has allocated). The volumes of one
// scene share the voxel grid (voxel size, block size), so one store serves every method's
// tracker: a scene's five methods compute each voxel's exact distance once, not five times.
class ExactVoxelDistances {
 public:
  ExactVoxelDistances(SignedDistanceFn exact_sdf, const fusion::GridConfig& grid);
  // The distances of block b (kNotComputed where not yet asked for); the pointer stays valid.
  float* block(const fusion::BlockIndex& b);
  // Exact distance of voxel `local` of block b (computed now; an undefined distance is stored as
  // +infinity, outside every band).
  float compute(const fusion::BlockIndex& b, size_t local) const;
  const fusion::GridConfig& grid() const { return grid_; }
  size_t blocks() const { return blocks_.size(); }
  static constexpr float kNotComputed = std::numeric_limits<float>::quiet_NaN();

 private:
  SignedDistanceFn exact_;
  fusion::GridConfig grid_;
  std::unordered_map<uint64_t, std::unique_ptr<float[]>> blocks_;  // pack_block_index -> distances
};

// One method's curve. Measures walk the volume block by block in parallel (oneTBB); the result
// does not depend on the thread count (per-block partial sums added in slot order).
class ConvergenceTracker {
 public:
  // band_mm > 0: the band half-width (normally the voxel size). `exact` may be shared with the
  // other trackers of the scene; measure() calls on trackers that share it must not overlap.
  ConvergenceTracker(std::shared_ptr<ExactVoxelDistances> exact, double band_mm);
  // A tracker with a store of its own, for a grid of voxel_size_mm / block_size.
  ConvergenceTracker(SignedDistanceFn exact_sdf, double band_mm, const fusion::GridConfig& grid);
  // The volume's grid must be the store's (voxel size and block size; else binfuse::Error).
  ConvergencePoint measure(const fusion::SceneFusion& fusion, size_t views);
  const std::vector<ConvergencePoint>& curve() const { return curve_; }

 private:
  std::shared_ptr<ExactVoxelDistances> exact_;
  float band_;
  std::vector<ConvergencePoint> curve_;
};

nlohmann::json to_json(const std::vector<ConvergencePoint>& curve);

}  // namespace binfuse::eval
