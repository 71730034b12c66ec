#include "binfuse/pose/pose_error.h"

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::pose {

PoseErrorMetric::PoseErrorMetric(std::vector<Eigen::Vector3f> model_points) {
  require(!model_points.empty(), "ADD / ADD-S need model points", "pose error model",
          "pass the model's vertices or surface samples");
  tree_ = std::make_unique<geometry::KdTree>(model_points);
}

double PoseErrorMetric::add(const Pose& estimated, const Pose& truth) const {
  const auto& pts = tree_->points();
  double sum = 0.0;
  for (const auto& m : pts) {
    const Eigen::Vector3d p = m.cast<double>();
    sum += (estimated * p - truth * p).norm();
  }
  return sum / static_cast<double>(pts.size());
}

double PoseErrorMetric::add_s(const Pose& estimated, const Pose& truth) const {
  const auto& pts = tree_->points();
  const Pose relative = truth.inverse() * estimated;  // estimated points in the true model frame
  std::vector<geometry::Neighbour> found;
  double sum = 0.0;
  for (const auto& m : pts) {
    tree_->knn((relative * m.cast<double>()).cast<float>(), 1, found);
    sum += std::sqrt(static_cast<double>(found[0].sq_distance));
  }
  return sum / static_cast<double>(pts.size());
}

}  // namespace binfuse::pose
