// Convergence of the fused signed distance (SPEC §9, the paper's Fig. 8): after each number of
// views, the mean absolute difference between the fused signed distance of the observed voxels
// in the band (|exact SDF| <= band) and the exact signed distance of their centres.
#pragma once

#include <Eigen/Core>
#include <functional>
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

// Remembers the exact SDF of every voxel it has seen (blocks never move), so that a curve over
// many view counts computes each voxel's exact distance once. Exact distances are computed in
// parallel (oneTBB) for the voxels new since the last call.
class ConvergenceTracker {
 public:
  // band_mm > 0: the band half-width (normally the truncation distance).
  ConvergenceTracker(SignedDistanceFn exact_sdf, double band_mm);
  ConvergencePoint measure(const fusion::SceneFusion& fusion, size_t views);
  const std::vector<ConvergencePoint>& curve() const { return curve_; }

 private:
  SignedDistanceFn exact_;
  float band_;
  std::unordered_map<uint64_t, float> cache_;  // (slot << 32 | local) -> exact SDF
  std::vector<ConvergencePoint> curve_;
};

nlohmann::json to_json(const std::vector<ConvergencePoint>& curve);

}  // namespace binfuse::eval
