// Pose errors of SPEC §10.2 (Hinterstoisser et al. 2012): ADD, the mean distance between the
// model points under the estimated and the true pose, and ADD-S, the mean distance from each
// model point under the estimated pose to the closest model point under the true pose (for parts
// with rotational symmetry, whose symmetric poses are indistinguishable). ADD-S uses a k-d tree
// over the model points, built once: distances are rigid-invariant, so the estimated points are
// moved into the true pose's model frame (T_gt^-1 T_est m) and looked up there.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "binfuse/core/pose.h"
#include "binfuse/geometry/knn.h"

namespace binfuse::pose {

enum class PoseErrorKind { add, add_s };

class PoseErrorMetric {
 public:
  // model_points: model frame, mm (for example the model mesh's vertices). Throws
  // binfuse::Error when empty.
  explicit PoseErrorMetric(std::vector<Eigen::Vector3f> model_points);
  double add(const Pose& estimated, const Pose& truth) const;
  double add_s(const Pose& estimated, const Pose& truth) const;
  double error(PoseErrorKind kind, const Pose& estimated, const Pose& truth) const {
    return kind == PoseErrorKind::add ? add(estimated, truth) : add_s(estimated, truth);
  }
  size_t size() const { return tree_->size(); }

 private:
  std::unique_ptr<geometry::KdTree> tree_;
};

// SPEC §10.2: a pose is correct when its error is below 0.1 d (ratio 0.1).
inline bool pose_is_correct(double error_mm, double diameter_mm, double ratio = 0.1) {
  return error_mm < ratio * diameter_mm;
}

}  // namespace binfuse::pose
