#include "binfuse/geometry/normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>

#include "binfuse/core/error.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/geometry/local_surface.h"

namespace binfuse::geometry {

void NormalEstimationConfig::validate(const std::string& where) const {
  require(neighbours >= 3,
          "normal estimation needs k >= 3 neighbours to define a plane (got " +
              std::to_string(neighbours) + ")",
          where + ".neighbours", "use e.g. 16");
  require(std::isfinite(max_radius_mm) && max_radius_mm >= 0.0,
          "max_radius_mm must be >= 0 (0 = no radius limit)", where + ".max_radius_mm",
          "use 0 or a positive distance in mm");
}

NormalEstimationStats estimate_normals(std::span<const Eigen::Vector3f> points,
                                       const Eigen::Vector3d& viewpoint,
                                       const NormalEstimationConfig& config,
                                       std::vector<Eigen::Vector3f>& normals) {
  config.validate("normal estimation config");
  normals.assign(points.size(), Eigen::Vector3f::Zero());
  NormalEstimationStats stats;
  stats.points = points.size();
  if (points.empty()) return stats;
  const KdTree tree(points);
  const float max_sq = static_cast<float>(config.max_radius_mm * config.max_radius_mm);
  std::atomic<size_t> degenerate{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
    std::vector<Neighbour> found;
    std::vector<Eigen::Vector3d> neighbourhood;
    found.reserve(static_cast<size_t>(config.neighbours));
    neighbourhood.reserve(static_cast<size_t>(config.neighbours));
    size_t local_degenerate = 0;
    for (size_t i = range.begin(); i < range.end(); ++i) {
      tree.knn(points[i], config.neighbours, found);
      neighbourhood.clear();
      for (const Neighbour& nb : found)
        if (config.max_radius_mm <= 0.0 || nb.sq_distance <= max_sq)
          neighbourhood.push_back(points[nb.index].cast<double>());
      LocalFrame frame;
      const Eigen::Vector3d p = points[i].cast<double>();
      if (fit_local_frame(neighbourhood, viewpoint, frame) == SurfaceFitStatus::ok) {
        // Orient at the point itself (the frame orients at the centroid; they agree except on
        // strongly curved patches seen edge-on).
        Eigen::Vector3d n = frame.n;
        if (n.dot(viewpoint - p) < 0.0) n = -n;
        normals[i] = n.cast<float>();
      } else {
        ++local_degenerate;
        const Eigen::Vector3d towards = viewpoint - p;
        normals[i] = (towards.norm() > 0.0 ? towards.normalized() : Eigen::Vector3d::UnitZ()).cast<float>();
      }
    }
    degenerate += local_degenerate;
  });
  stats.degenerate = degenerate.load();
  return stats;
}

NormalEstimationStats estimate_normals(PointCloud& cloud, const Eigen::Vector3d& viewpoint,
                                       const NormalEstimationConfig& config) {
  std::vector<Eigen::Vector3f> normals;
  const NormalEstimationStats stats = estimate_normals(cloud.points, viewpoint, config, normals);
  cloud.normals = std::move(normals);
  return stats;
}

}  // namespace binfuse::geometry
