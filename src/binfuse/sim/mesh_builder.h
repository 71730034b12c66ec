// Closed triangle meshes from primitives (revolved profiles, prisms, tori, boxes) for the
// procedural ROBI-like parts (SPEC §11 "Scene"). Every builder returns a closed, outward-oriented
// mesh (each edge shared by exactly two triangles in opposite directions), units mm.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "binfuse/core/mesh.h"

namespace binfuse::sim {

// Surface of revolution about the z axis. `profile` holds (r, z) points, r >= 0. Open profile
// (closed_loop = false): it must start and end on the axis (r = 0), running along the outside
// from bottom to top. Closed loop (closed_loop = true, all r > 0): the last point connects to the
// first, counter-clockwise in the (r, z) plane (up the outside, down the inside), which makes a
// through-bore.
Mesh make_revolved(const std::vector<Eigen::Vector2d>& profile, int segments, bool closed_loop = false);

// Prism from z0 to z1 over a polygon (counter-clockwise seen from +z, star-shaped about the
// origin). With a hole polygon (same point count, also counter-clockwise, each point on the ray of
// its outline point), the prism is a tube.
Mesh make_prism(const std::vector<Eigen::Vector2d>& outline, double z0, double z1,
                const std::vector<Eigen::Vector2d>& hole = {});

// Axis-aligned box of the given size centred at the origin.
Mesh make_box(const Eigen::Vector3d& size);

// Torus about the z axis: major radius R (centre line), minor radius r.
Mesh make_torus(double major_radius, double minor_radius, int major_segments, int minor_segments);

// Regular polygon / circle samples (counter-clockwise), radius r, n points, starting at angle a0.
std::vector<Eigen::Vector2d> circle_points(double r, int n, double a0 = 0.0);

Mesh transformed(const Mesh& mesh, const Eigen::Isometry3d& transform);

// Edge statistics: a closed oriented 2-manifold has no open edges and no edges used more than twice.
struct MeshTopology {
  size_t open_edges = 0;         // directed edges without the opposite edge
  size_t non_manifold_edges = 0; // undirected edges used by more than two triangles
  bool closed() const { return open_edges == 0 && non_manifold_edges == 0; }
};
MeshTopology mesh_topology(const Mesh& mesh);

// Signed volume by the divergence theorem (positive for outward-oriented closed meshes), mm^3.
double signed_volume(const Mesh& mesh);

// Accumulates closed components into one mesh with a material slot per triangle and the
// convex pieces that the physics uses as collision shapes.
class PartBuilder {
 public:
  // Appends `component` with material slot `material`. When `convex_piece` is true its vertices
  // form one convex collision piece.
  void add(const Mesh& component, uint16_t material, bool convex_piece = true);
  // Adds a convex collision piece without geometry (for example the hull of a tooth ring).
  void add_convex_piece(std::vector<Eigen::Vector3f> points) { pieces_.push_back(std::move(points)); }
  // Moves the mesh and the collision pieces (to put the origin near the centre of mass).
  void translate(const Eigen::Vector3f& offset);

  Mesh mesh;
  std::vector<uint16_t> triangle_materials;
  const std::vector<std::vector<Eigen::Vector3f>>& convex_pieces() const { return pieces_; }

 private:
  std::vector<std::vector<Eigen::Vector3f>> pieces_;
};

}  // namespace binfuse::sim
