// Synthetic scenes for the pose tests: a model's surface placed at known poses, seen from a
// camera above (only surface facing the camera kept, no occlusion test), on a floor plane, with
// optional Gaussian noise along the viewing ray. Independent of the detector: the truth is the
// pose we put the model at.
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "binfuse/core/point_cloud.h"
#include "binfuse/core/pose.h"
#include "binfuse/pose/sampling.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::test {

inline Pose make_test_pose(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

// An asymmetric test part (no rotation maps it onto itself, so ADD applies): a 50 x 30 x 8 mm
// base plate, a 8 x 30 x 25 mm upright at one end and a 14 x 10 x 10 mm block off-centre on the
// other side. Diameter about 60 mm.
inline Mesh make_test_part() {
  Mesh m;
  auto add = [&m](const Eigen::Vector3d& size, const Eigen::Vector3d& at) {
    Pose T = Pose::Identity();
    T.translation() = at;
    const Mesh b = sim::transformed(sim::make_box(size), T);
    const auto base = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (const Triangle& t : b.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  add({50, 30, 8}, {0, 0, 4});
  add({8, 30, 25}, {21, 0, 20.5});
  add({14, 10, 10}, {-12, 7, 13});
  return m;
}

struct TestSceneConfig {
  Eigen::Vector3d camera{0, 0, 500};  // looking down at the floor z = 0
  double spacing_mm = 0.7;            // surface sample spacing
  double noise_mm = 0.0;              // sigma along the viewing ray
  double floor_half_size_mm = 0.0;    // 0: no floor
  uint32_t seed = 7;
  bool with_normals = false;          // the true surface normals (the floor's: +z)
};

// Model surface samples under each pose (facing the camera) + the floor; normals on request.
inline PointCloud make_test_scene(const Mesh& model, const std::vector<Pose>& poses,
                                  const TestSceneConfig& c) {
  const PointCloud surface = pose::sample_mesh_surface(model, c.spacing_mm);
  std::mt19937 rng(c.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  PointCloud scene;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    Eigen::Vector3d q = p;
    if (c.noise_mm > 0.0) q += c.noise_mm * noise(rng) * (c.camera - p).normalized();
    scene.points.push_back(q.cast<float>());
    if (c.with_normals) scene.normals.push_back(n.cast<float>());
  };
  for (const Pose& T : poses)
    for (size_t i = 0; i < surface.size(); ++i) {
      const Eigen::Vector3d p = T * surface.points[i].cast<double>();
      const Eigen::Vector3d n = T.linear() * surface.normals[i].cast<double>();
      if (n.dot(c.camera - p) > 0.0) add(p, n);
    }
  if (c.floor_half_size_mm > 0.0)
    for (double x = -c.floor_half_size_mm; x <= c.floor_half_size_mm; x += c.spacing_mm)
      for (double y = -c.floor_half_size_mm; y <= c.floor_half_size_mm; y += c.spacing_mm) add({x, y, 0.0}, Eigen::Vector3d::UnitZ());
  return scene;
}

}  // namespace binfuse::test
