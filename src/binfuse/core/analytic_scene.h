// Scenes of analytic primitives (planes, spheres, oriented boxes) with exact ray casting and exact
// signed distance. They give fusion, meshing and evaluation tests an independent truth, and they
// are the built-in demo scene ("spheres and boxes in a bin") until the simulator takes over.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"

namespace binfuse {

struct AnalyticShape {
  enum class Kind { Plane, Sphere, Box };
  Kind kind = Kind::Sphere;
  Pose T_world_shape = Pose::Identity();  // plane: origin on it, normal = local +z
  double radius_mm = 0.0;                 // sphere
  Eigen::Vector3d half_extent_mm = Eigen::Vector3d::Zero();  // box
  int id = 0;                             // object id (0 = background / bin)

  // Signed distance of world point p to this shape (negative inside; plane: below it).
  double signed_distance(const Eigen::Vector3d& p) const;
  // Smallest ray parameter t in (t_min, t_max) where origin + t dir hits the surface.
  std::optional<double> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                  double t_min, double t_max) const;
};

struct RayHit {
  double t = 0.0;
  int shape = -1;  // index into AnalyticScene::shapes
};

struct DepthRenderConfig {
  double noise_std_mm = 0.0;   // additive Gaussian noise on valid depths
  unsigned long long seed = 1; // noise is deterministic for a seed
};

class AnalyticScene {
 public:
  std::vector<AnalyticShape> shapes;

  AnalyticScene& add_plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, int id = 0);
  AnalyticScene& add_sphere(const Eigen::Vector3d& centre, double radius_mm, int id = 0);
  AnalyticScene& add_box(const Pose& T_world_box, const Eigen::Vector3d& half_extent_mm, int id = 0);

  // Signed distance of the union of all shapes (exact outside the shapes and, for disjoint
  // shapes, inside too).
  double signed_distance(const Eigen::Vector3d& p) const;
  std::optional<RayHit> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                double t_max = 1e9) const;
  // Exact depth image (mm along the optical axis, 0 where the ray hits nothing).
  DepthImage render_depth(const Camera& camera, const Pose& T_world_camera,
                          const DepthRenderConfig& config = {}) const;

  // The demo scene: an open bin (inner 280 x 190 x 90 mm, 4 mm walls, floor at z = 0, centred
  // on the origin) holding spheres and boxes, object ids 1..n.
  static AnalyticScene demo_bin();
};

// Camera poses on a dome looking at `target` (elevations from elevation_min_deg to 90 degrees,
// distance_mm from the target), deterministic, in a sweep order.
std::vector<Pose> dome_poses(int count, const Eigen::Vector3d& target, double distance_mm,
                             double elevation_min_deg = 45.0);

}  // namespace binfuse
