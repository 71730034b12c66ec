// Point-to-plane ICP (Chen & Medioni 1991; the linearised least squares of Low 2004), the
// refinement step of SPEC §10.1. The scene points near a hypothesis, moved into the model frame
// by the current pose, are matched to their nearest dense model samples (k-d tree over the model,
// built once) and the plane is the model's exact tangent plane (its normal from the CAD surface):
// estimated scene normals, noisy and biased at edges, are not needed. Pairs farther than the
// current rejection distance are dropped (clutter, the bin floor, the far side); the distance
// starts at max_correspondence_mm and shrinks by `shrink` per iteration down to
// min_correspondence_mm, so that a rough start still finds its surface and the end is not pulled
// by neighbours. The 6x6 normal equations of sum ((U s - m) . n_m)^2 give a small-angle update of
// U = T_model_scene. Converged when the update is below both thresholds at the final distance.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>

#include "binfuse/core/pose.h"
#include "binfuse/geometry/knn.h"

namespace binfuse::pose {

struct IcpConfig {
  int max_iterations = 30;
  double max_correspondence_mm = 5.0;  // first rejection distance; the detector sets 0.1 d
  double min_correspondence_mm = 1.0;  // final rejection distance; the detector sets 0.02 d
  double shrink = 0.7;                 // rejection distance factor per iteration
  double convergence_translation_mm = 1e-2;  // stop when the update moves less than this ...
  double convergence_rotation_deg = 1e-2;    // ... and rotates less than this
  int min_correspondences = 6;  // fewer inliers: stop, keep the last pose
  void validate(const std::string& where) const;
};

struct IcpResult {
  Pose T_scene_model = Pose::Identity();
  int iterations = 0;
  bool converged = false;
  double rmse_mm = 0.0;         // point-to-plane residual over the last iteration's inliers
  size_t inliers = 0;           // accepted correspondences in the last iteration
  double inlier_fraction = 0.0; // inliers / scene points given
};

// scene_points: scene frame (the ones near the hypothesis); model_tree over dense model samples
// (model frame) with model_normals one unit normal per sample. Throws binfuse::Error for
// mismatched sizes or a bad config.
IcpResult refine_point_to_plane(std::span<const Eigen::Vector3f> scene_points,
                                const geometry::KdTree& model_tree,
                                std::span<const Eigen::Vector3f> model_normals,
                                const Pose& initial_T_scene_model, const IcpConfig& config = {});

}  // namespace binfuse::pose
