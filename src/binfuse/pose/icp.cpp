#include "binfuse/pose/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "binfuse/core/error.h"

namespace binfuse::pose {

void IcpConfig::validate(const std::string& where) const {
  require(max_iterations >= 1 && max_iterations <= 1000, "ICP iterations must be in [1, 1000]",
          where + ".max_iterations", "use 30");
  require(std::isfinite(max_correspondence_mm) && max_correspondence_mm > 0.0 &&
              std::isfinite(min_correspondence_mm) && min_correspondence_mm > 0.0 &&
              min_correspondence_mm <= max_correspondence_mm,
          "the ICP correspondence distances must satisfy 0 < min <= max",
          where + ".min_correspondence_mm / max_correspondence_mm", "use 0.02 d and 0.1 d");
  require(std::isfinite(shrink) && shrink > 0.0 && shrink <= 1.0, "the ICP shrink factor must be in (0, 1]",
          where + ".shrink", "use 0.7");
  require(convergence_translation_mm >= 0.0 && convergence_rotation_deg >= 0.0,
          "ICP convergence thresholds must be >= 0", where + ".convergence_*", "use 0.01");
  require(min_correspondences >= 6, "ICP needs at least 6 correspondences for 6 unknowns",
          where + ".min_correspondences", "use 6 or more");
}

IcpResult refine_point_to_plane(std::span<const Eigen::Vector3f> scene_points,
                                const geometry::KdTree& model_tree,
                                std::span<const Eigen::Vector3f> model_normals,
                                const Pose& initial, const IcpConfig& config) {
  config.validate("ICP config");
  require(model_normals.size() == model_tree.size(), "ICP: one model normal per model point needed",
          "model_normals", "pass the model's normals");
  IcpResult result;
  result.T_scene_model = initial;
  if (scene_points.empty() || model_tree.size() == 0) return result;
  const auto& model = model_tree.points();
  const double rot_limit = config.convergence_rotation_deg * std::numbers::pi / 180.0;
  Pose U = initial.inverse();  // model_from_scene
  double distance = config.max_correspondence_mm;
  std::vector<geometry::Neighbour> found;
  for (int it = 0; it < config.max_iterations; ++it) {
    const double max_sq = distance * distance;
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    size_t inliers = 0;
    double sq_sum = 0.0;
    for (const Eigen::Vector3f& s : scene_points) {
      const Eigen::Vector3d p = U * s.cast<double>();
      model_tree.knn(p.cast<float>(), 1, found);
      if (found.empty() || found[0].sq_distance > max_sq) continue;
      const Eigen::Vector3d n = model_normals[found[0].index].cast<double>();
      const double r = (p - model[found[0].index].cast<double>()).dot(n);
      Eigen::Matrix<double, 6, 1> J;
      J << p.cross(n), n;
      A.noalias() += J * J.transpose();
      b.noalias() -= J * r;
      sq_sum += r * r;
      ++inliers;
    }
    result.inliers = inliers;
    result.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(scene_points.size());
    result.rmse_mm = inliers > 0 ? std::sqrt(sq_sum / static_cast<double>(inliers)) : 0.0;
    if (inliers < static_cast<size_t>(config.min_correspondences)) break;
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) break;
    const Eigen::Vector3d omega = x.head<3>();
    const double angle = omega.norm();
    Pose delta = Pose::Identity();
    if (angle > 0.0) delta.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    delta.translation() = x.tail<3>();
    U = delta * U;
    result.iterations = it + 1;
    const bool at_final = distance <= config.min_correspondence_mm;
    if (at_final && x.tail<3>().norm() < config.convergence_translation_mm && angle < rot_limit) {
      result.converged = true;
      break;
    }
    distance = std::max(config.min_correspondence_mm, distance * config.shrink);
  }
  result.T_scene_model = U.inverse();
  return result;
}

}  // namespace binfuse::pose
