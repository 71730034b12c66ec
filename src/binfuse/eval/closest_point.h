// Exact closest-point queries on a labelled triangle surface (SPEC §9: "reconstructed vertex ->
// closest point on the true surface"), with Embree 3's BVH point query (rtcPointQuery) and an exact
// point-triangle distance in the callback. Also the signed distance to a set of closed meshes, for
// the convergence curve (paper Fig. 8).
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

#include "binfuse/core/mesh.h"

namespace binfuse::eval {

// Closest point of triangle (a, b, c) to p (exact; Voronoi regions of vertices, edges and face).
Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                          const Eigen::Vector3f& b, const Eigen::Vector3f& c);

struct ClosestPoint {
  bool found = false;            // false when nothing lies within the query radius
  float distance = std::numeric_limits<float>::infinity();  // mm
  Eigen::Vector3f point{0, 0, 0};  // closest surface point, world mm
  uint32_t triangle = 0;         // index into the surface's triangles
  int32_t label = -1;            // the triangle's label (eval: 0 = bin, k = Object_k)
};

// An immutable triangle surface (world frame, mm) with one integer label per triangle. Queries are
// thread-safe.
class ClosestPointSurface {
 public:
  // Throws binfuse::Error when labels do not have one entry per triangle or the mesh is invalid.
  ClosestPointSurface(Mesh mesh, std::vector<int32_t> triangle_labels);
  ~ClosestPointSurface();
  ClosestPointSurface(const ClosestPointSurface&) = delete;
  ClosestPointSurface& operator=(const ClosestPointSurface&) = delete;

  // Closest point within max_distance_mm (infinite: anywhere).
  ClosestPoint closest(const Eigen::Vector3f& p,
                       float max_distance_mm = std::numeric_limits<float>::infinity()) const;
  // Signed distance: negative behind the surface (against the outward face normal at the closest
  // point; exact for points whose closest point is inside a face, and for edges whose faces meet at
  // less than 90 degrees). Meshes must be closed and outward oriented for the sign to mean inside.
  float signed_distance(const Eigen::Vector3f& p,
                        float max_distance_mm = std::numeric_limits<float>::infinity()) const;

  const Mesh& mesh() const { return mesh_; }
  const std::vector<int32_t>& labels() const { return labels_; }

 private:
  Mesh mesh_;
  std::vector<int32_t> labels_;
  std::vector<Eigen::Vector3f> face_normals_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace binfuse::eval
