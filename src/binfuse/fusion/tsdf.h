// TSDF baseline (SPEC §6, Curless-Levoy / KinectFusion): uniform weights (+1 per observation),
// weighted running mean of the projective SDF clamped to [-t, t] by the engine. "TSDF w/ W_thr"
// meshes only voxels observed at least W_thr times (remove_voxels_below_weight or the gate).
#pragma once

#include <cstddef>
#include <limits>

#include "binfuse/fusion/sparse_grid.h"

namespace binfuse::fusion {

struct TsdfVoxel {
  float sdf = 0.0f;     // weighted mean of F, mm
  float weight = 0.0f;  // number of observations (0 = never observed)
};

struct TsdfConfig {
  // Cap on the weight (0 = none, SPEC §6 uses none); a cap makes the volume adapt to change.
  double max_weight = 0.0;
  // W_thr of "TSDF w/ W_thr": voxels with fewer observations are not meshed (SPEC §6: 3).
  double weight_threshold = 3.0;
};

struct TsdfPolicy {
  using Voxel = TsdfVoxel;
  float max_weight = std::numeric_limits<float>::infinity();

  explicit TsdfPolicy(const TsdfConfig& config = {})
      : max_weight(config.max_weight > 0.0 ? static_cast<float>(config.max_weight)
                                           : std::numeric_limits<float>::infinity()) {}

  void update(Voxel& voxel, float sdf_mm, size_t /*pixel_index*/) const {
    const float w = voxel.weight;
    voxel.sdf = (voxel.sdf * w + sdf_mm) / (w + 1.0f);
    voxel.weight = std::min(w + 1.0f, max_weight);
  }
};

// Marching-cubes adapter for TSDF voxels: a voxel takes part when its weight reaches min_weight
// (1 for plain TSDF, W_thr for "TSDF w/ W_thr").
struct TsdfSurface {
  float min_weight = 1.0f;
  static constexpr size_t kNumAttributes = 1;
  static constexpr const char* kAttributeNames[kNumAttributes] = {"weight"};

  bool usable(const TsdfVoxel& v) const { return v.weight > 0.0f && v.weight >= min_weight; }
  float sdf(const TsdfVoxel& v) const { return v.sdf; }
  bool edge_gate(const TsdfVoxel&, const TsdfVoxel&) const { return true; }
  void attributes(const TsdfVoxel& v, float* out) const { out[0] = v.weight; }
};

// Resets (to "never observed") every voxel with 0 < weight < threshold; returns how many.
size_t remove_voxels_below_weight(SparseGrid<TsdfVoxel>& grid, float threshold);

}  // namespace binfuse::fusion
