// Triangle mesh: vertices (mm), triangles (indices), per-vertex normals and named per-vertex float
// attributes (for example "sigma" and "inlier_probability" of the PSDF surface, SPEC §8).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace binfuse {

using Triangle = std::array<uint32_t, 3>;

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Triangle> triangles;
  std::vector<Eigen::Vector3f> normals;  // empty, or one per vertex
  std::map<std::string, std::vector<float>> vertex_attributes;  // each one value per vertex

  size_t num_vertices() const { return vertices.size(); }
  size_t num_triangles() const { return triangles.size(); }
  bool empty() const { return vertices.empty(); }
  // Throws binfuse::Error naming `where` when an index is out of range, a vertex is non-finite, or
  // normals / attributes do not have one entry per vertex.
  void validate(const std::string& where) const;
  // Sum of triangle areas, mm^2.
  double surface_area() const;
  // Area-weighted vertex normals from the triangles (overwrites `normals`).
  void compute_vertex_normals();
};

}  // namespace binfuse
