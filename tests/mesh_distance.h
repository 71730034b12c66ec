// Distances between meshes for tests: the exact point-to-triangle distances of the evaluation
// module (eval::ClosestPointSurface, Embree point queries; peer-tested against Open3D's
// RaycastingScene in tests/realdata/eval_closest_point_open3d_test.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/eval/closest_point.h"

namespace binfuse::test {

// Mean distance from each point to the surface of `mesh` (exact).
inline double mean_point_to_mesh_distance(const std::vector<Eigen::Vector3f>& points, const Mesh& mesh) {
  if (points.empty() || mesh.triangles.empty()) return 0.0;
  Mesh triangles_only;
  triangles_only.vertices = mesh.vertices;
  triangles_only.triangles = mesh.triangles;
  const eval::ClosestPointSurface surface(std::move(triangles_only), std::vector<int32_t>(mesh.triangles.size(), 1));
  double sum = 0.0;
  for (const auto& p : points) sum += static_cast<double>(surface.closest(p).distance);
  return sum / static_cast<double>(points.size());
}

}  // namespace binfuse::test
