#include "open3d_distance.h"

#include <open3d/Open3D.h>
#include <open3d/t/geometry/RaycastingScene.h>

namespace binfuse::peers {

std::vector<float> open3d_point_to_mesh_distance(const Mesh& mesh, const std::vector<Eigen::Vector3f>& points) {
  namespace core = open3d::core;
  std::vector<float> vertices(mesh.vertices.size() * 3), queries(points.size() * 3);
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vertices[3 * i + static_cast<size_t>(k)] = mesh.vertices[i][k];
  std::vector<uint32_t> triangles(mesh.triangles.size() * 3);
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    for (size_t k = 0; k < 3; ++k) triangles[3 * i + k] = mesh.triangles[i][k];
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) queries[3 * i + static_cast<size_t>(k)] = points[i][k];
  open3d::t::geometry::RaycastingScene scene;
  scene.AddTriangles(core::Tensor(vertices, {static_cast<int64_t>(mesh.vertices.size()), 3}, core::Float32),
                     core::Tensor(triangles, {static_cast<int64_t>(mesh.triangles.size()), 3}, core::UInt32));
  const core::Tensor d =
      scene.ComputeDistance(core::Tensor(queries, {static_cast<int64_t>(points.size()), 3}, core::Float32));
  const core::Tensor c = d.Contiguous();
  const float* data = c.GetDataPtr<float>();
  return std::vector<float>(data, data + points.size());
}

}  // namespace binfuse::peers
