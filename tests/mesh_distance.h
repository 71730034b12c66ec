// Distances between meshes for tests and benchmarks: point-to-triangle distances with candidate
// triangles found through a k-d tree (nanoflann) over the target mesh's vertices.
#pragma once

#include <nanoflann.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "binfuse/core/mesh.h"

namespace binfuse::test {

struct PointSetAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

using VertexTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointSetAdaptor>,
                                                       PointSetAdaptor, 3>;

// Closest point on triangle (a, b, c) to p (Voronoi-region walk, Ericson, Real-Time Collision
// Detection, section 5.1.5).
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Mean distance from each point to the surface of `mesh`, searching the triangles around the
// k nearest vertices (exact for meshes whose triangles are small against the distances measured).
inline double mean_point_to_mesh_distance(const std::vector<Eigen::Vector3f>& points, const Mesh& mesh,
                                          size_t k = 8) {
  if (points.empty() || mesh.triangles.empty()) return 0.0;
  std::vector<std::vector<uint32_t>> incident(mesh.vertices.size());
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t]) incident[v].push_back(t);
  PointSetAdaptor adaptor{mesh.vertices};
  VertexTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  k = std::min(k, mesh.vertices.size());
  std::vector<uint32_t> index(k);
  std::vector<float> d2(k);
  double sum = 0.0;
  for (const auto& pf : points) {
    tree.knnSearch(pf.data(), k, index.data(), d2.data());
    const Eigen::Vector3d p = pf.cast<double>();
    double best = std::sqrt(static_cast<double>(d2[0]));
    for (uint32_t v : index)
      for (uint32_t t : incident[v]) {
        const Triangle& tri = mesh.triangles[t];
        const Eigen::Vector3d q = closest_point_on_triangle(p, mesh.vertices[tri[0]].cast<double>(),
                                                            mesh.vertices[tri[1]].cast<double>(),
                                                            mesh.vertices[tri[2]].cast<double>());
        best = std::min(best, (q - p).norm());
      }
    sum += best;
  }
  return sum / static_cast<double>(points.size());
}

}  // namespace binfuse::test
