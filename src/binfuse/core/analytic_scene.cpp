#include "binfuse/core/analytic_scene.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>
#include <random>

namespace binfuse {

double AnalyticShape::signed_distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = T_world_shape.inverse() * p;
  switch (kind) {
    case Kind::Plane:
      return q.z();
    case Kind::Sphere:
      return q.norm() - radius_mm;
    case Kind::Box: {
      const Eigen::Vector3d d = q.cwiseAbs() - half_extent_mm;
      const double outside = d.cwiseMax(0.0).norm();
      const double inside = std::min(d.maxCoeff(), 0.0);
      return outside + inside;
    }
  }
  return 0.0;
}

std::optional<double> AnalyticShape::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                               double t_min, double t_max) const {
  const Pose inv = T_world_shape.inverse();
  const Eigen::Vector3d o = inv * origin;
  const Eigen::Vector3d d = inv.linear() * dir;
  auto in_range = [&](double t) { return t > t_min && t < t_max; };
  switch (kind) {
    case Kind::Plane: {
      if (std::abs(d.z()) < 1e-15) return std::nullopt;
      const double t = -o.z() / d.z();
      return in_range(t) ? std::optional<double>(t) : std::nullopt;
    }
    case Kind::Sphere: {
      const double a = d.squaredNorm();
      const double b = o.dot(d);
      const double c = o.squaredNorm() - radius_mm * radius_mm;
      const double disc = b * b - a * c;
      if (disc < 0.0) return std::nullopt;
      const double sq = std::sqrt(disc);
      const double t0 = (-b - sq) / a, t1 = (-b + sq) / a;
      if (in_range(t0)) return t0;
      if (in_range(t1)) return t1;
      return std::nullopt;
    }
    case Kind::Box: {
      double t_near = -std::numeric_limits<double>::infinity();
      double t_far = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-15) {
          if (std::abs(o[i]) > half_extent_mm[i]) return std::nullopt;
          continue;
        }
        double ta = (-half_extent_mm[i] - o[i]) / d[i];
        double tb = (half_extent_mm[i] - o[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        t_near = std::max(t_near, ta);
        t_far = std::min(t_far, tb);
      }
      if (t_near > t_far) return std::nullopt;
      if (in_range(t_near)) return t_near;
      if (in_range(t_far)) return t_far;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

AnalyticScene& AnalyticScene::add_plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, int id) {
  AnalyticShape s;
  s.kind = AnalyticShape::Kind::Plane;
  const Eigen::Vector3d n = normal.normalized();
  s.T_world_shape.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  s.T_world_shape.translation() = point;
  s.id = id;
  shapes.push_back(s);
  return *this;
}

AnalyticScene& AnalyticScene::add_sphere(const Eigen::Vector3d& centre, double radius_mm, int id) {
  AnalyticShape s;
  s.kind = AnalyticShape::Kind::Sphere;
  s.T_world_shape.translation() = centre;
  s.radius_mm = radius_mm;
  s.id = id;
  shapes.push_back(s);
  return *this;
}

AnalyticScene& AnalyticScene::add_box(const Pose& T_world_box, const Eigen::Vector3d& half_extent_mm, int id) {
  AnalyticShape s;
  s.kind = AnalyticShape::Kind::Box;
  s.T_world_shape = T_world_box;
  s.half_extent_mm = half_extent_mm;
  s.id = id;
  shapes.push_back(s);
  return *this;
}

double AnalyticScene::signed_distance(const Eigen::Vector3d& p) const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : shapes) d = std::min(d, s.signed_distance(p));
  return d;
}

std::optional<RayHit> AnalyticScene::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                             double t_max) const {
  std::optional<RayHit> best;
  for (size_t i = 0; i < shapes.size(); ++i) {
    const auto t = shapes[i].intersect(origin, dir, 1e-9, best ? best->t : t_max);
    if (t) best = RayHit{*t, static_cast<int>(i)};
  }
  return best;
}

DepthImage AnalyticScene::render_depth(const Camera& camera, const Pose& T_world_camera,
                                       const DepthRenderConfig& config) const {
  camera.validate("camera");
  DepthImage depth(camera.height, camera.width, 0.0f);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  tbb::parallel_for(0, camera.height, [&](int v) {
    // One generator per row, seeded by (seed, row): deterministic for any thread count.
    std::mt19937_64 rng(config.seed * 1000003ULL + static_cast<unsigned long long>(v));
    std::normal_distribution<double> noise(0.0, 1.0);
    float* row = depth.ptr<float>(v);
    for (int u = 0; u < camera.width; ++u) {
      // Direction with camera z = 1: the ray parameter is the depth along the optical axis.
      const Eigen::Vector3d d = R * Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      const auto hit = raycast(origin, d);
      if (!hit) continue;
      double z = hit->t;
      if (config.noise_std_mm > 0.0) z += config.noise_std_mm * noise(rng);
      row[u] = z > 0.0 ? static_cast<float>(z) : 0.0f;
    }
  });
  return depth;
}

AnalyticScene AnalyticScene::demo_bin() {
  AnalyticScene scene;
  const double wall = 4.0, inner_x = 280.0, inner_y = 190.0, height = 90.0;
  auto box = [&](Eigen::Vector3d centre, Eigen::Vector3d half, int id, double yaw = 0.0) {
    Pose p = Pose::Identity();
    p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.translation() = centre;
    scene.add_box(p, half, id);
  };
  // Bin: floor slab (top face at z = 0) and four walls, id 0.
  box({0, 0, -wall / 2}, {inner_x / 2 + wall, inner_y / 2 + wall, wall / 2}, 0);
  box({inner_x / 2 + wall / 2, 0, height / 2}, {wall / 2, inner_y / 2 + wall, height / 2}, 0);
  box({-inner_x / 2 - wall / 2, 0, height / 2}, {wall / 2, inner_y / 2 + wall, height / 2}, 0);
  box({0, inner_y / 2 + wall / 2, height / 2}, {inner_x / 2, wall / 2, height / 2}, 0);
  box({0, -inner_y / 2 - wall / 2, height / 2}, {inner_x / 2, wall / 2, height / 2}, 0);
  // Parts: spheres resting on the floor and boxes, some rotated.
  scene.add_sphere({-80, -40, 25}, 25, 1);
  scene.add_sphere({60, 50, 18}, 18, 2);
  scene.add_sphere({10, -55, 12}, 12, 3);
  box({-70, 45, 15}, {30, 20, 15}, 4, 0.4);
  box({75, -35, 10}, {22, 14, 10}, 5, -0.7);
  box({5, 30, 8}, {15, 15, 8}, 6, 0.2);
  return scene;
}

std::vector<Pose> dome_poses(int count, const Eigen::Vector3d& target, double distance_mm,
                             double elevation_min_deg) {
  std::vector<Pose> poses;
  if (count <= 0) return poses;
  poses.push_back(look_at(target + Eigen::Vector3d(0, 0, distance_mm), target, Eigen::Vector3d::UnitY()));
  const int rings = count > 8 ? 3 : 1;
  const int rest = count - 1;
  int made = 0;
  for (int r = 0; r < rings && made < rest; ++r) {
    const double elevation = (90.0 - (90.0 - elevation_min_deg) * (r + 1) / rings) * std::numbers::pi / 180.0;
    const int in_ring = (r == rings - 1) ? rest - made : rest / rings;
    for (int k = 0; k < in_ring; ++k, ++made) {
      const double azimuth = 2.0 * std::numbers::pi * (k + 0.5 * r) / in_ring;
      const Eigen::Vector3d eye = target + distance_mm * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                                                          std::cos(elevation) * std::sin(azimuth),
                                                                          std::sin(elevation));
      poses.push_back(look_at(eye, target, Eigen::Vector3d::UnitZ()));
    }
  }
  return poses;
}

}  // namespace binfuse
