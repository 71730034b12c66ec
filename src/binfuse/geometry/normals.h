// PCA normal estimation for unorganised point clouds, oriented towards a viewpoint (SPEC §10.1:
// "normals estimated the same way for every input (PCA over a fixed neighbourhood), oriented
// towards the camera side"). The normal of a point is the smallest-variance axis of its k nearest
// neighbours (the point itself included), found with the k-d tree of knn.h; it is flipped so that
// n . (viewpoint - p) >= 0. Neighbourhoods that define no plane (fewer than 3 points, coincident or
// collinear points) get the unit direction towards the viewpoint and are counted.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "binfuse/core/point_cloud.h"

namespace binfuse::geometry {

struct NormalEstimationConfig {
  int neighbours = 16;  // k of the PCA neighbourhood, the point itself included; >= 3
  // 0: plain kNN. > 0: neighbours farther than this (mm) are dropped before the PCA, so that a
  // sparse cloud does not bend normals across gaps.
  double max_radius_mm = 0.0;
  void validate(const std::string& where) const;
};

struct NormalEstimationStats {
  size_t points = 0;
  size_t degenerate = 0;  // got the direction towards the viewpoint
};

// One unit normal per point (points must be finite). Parallel over points (oneTBB); identical
// results for any thread count.
NormalEstimationStats estimate_normals(std::span<const Eigen::Vector3f> points,
                                       const Eigen::Vector3d& viewpoint,
                                       const NormalEstimationConfig& config,
                                       std::vector<Eigen::Vector3f>& normals);

// Fills cloud.normals (replacing any present).
NormalEstimationStats estimate_normals(PointCloud& cloud, const Eigen::Vector3d& viewpoint,
                                       const NormalEstimationConfig& config = {});

}  // namespace binfuse::geometry
