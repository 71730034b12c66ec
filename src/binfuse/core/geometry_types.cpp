// Validation and small computations on PointCloud and Mesh.
#include <Eigen/Geometry>
#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/core/mesh.h"
#include "binfuse/core/point_cloud.h"

namespace binfuse {

void PointCloud::validate(const std::string& where) const {
  require(normals.empty() || normals.size() == points.size(),
          "point cloud has " + std::to_string(normals.size()) + " normals for " +
              std::to_string(points.size()) + " points",
          where, "give one normal per point or none");
  for (const auto& [name, values] : attributes)
    require(values.size() == points.size(),
            "attribute '" + name + "' has " + std::to_string(values.size()) + " values for " +
                std::to_string(points.size()) + " points",
            where, "give one value per point");
}

void Mesh::validate(const std::string& where) const {
  const auto n = static_cast<uint32_t>(vertices.size());
  // Per element: `if (...) throw` rather than require(), so that no message string is built for
  // every index (require() with a composed message made this loop dominate PLY reading/writing).
  for (size_t t = 0; t < triangles.size(); ++t)
    for (uint32_t index : triangles[t])
      if (index >= n)
        throw Error("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(index) +
                        " of " + std::to_string(n),
                    where, "the file's faces must index existing vertices");
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite())
      throw Error("vertex " + std::to_string(i) + " is not finite", where,
                  "remove NaN / infinite vertices");
  require(normals.empty() || normals.size() == vertices.size(),
          "mesh has " + std::to_string(normals.size()) + " normals for " +
              std::to_string(vertices.size()) + " vertices",
          where, "give one normal per vertex or none");
  for (const auto& [name, values] : vertex_attributes)
    require(values.size() == vertices.size(),
            "vertex attribute '" + name + "' has " + std::to_string(values.size()) +
                " values for " + std::to_string(vertices.size()) + " vertices",
            where, "give one value per vertex");
}

double Mesh::surface_area() const {
  double area = 0.0;
  for (const Triangle& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = vertices[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

void Mesh::compute_vertex_normals() {
  std::vector<Eigen::Vector3d> sum(vertices.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 x area: area weighting
    for (uint32_t i : t) sum[i] += n;
  }
  normals.resize(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const double len = sum[i].norm();
    normals[i] = len > 0.0 ? Eigen::Vector3f((sum[i] / len).cast<float>()) : Eigen::Vector3f::Zero();
  }
}

}  // namespace binfuse
