#include "binfuse/sim/dome.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "binfuse/core/error.h"

namespace binfuse::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Splits `total` views over rings in proportion to the ring circumference (cos elevation), by
// largest remainder, so neighbouring views are about equally far apart on every ring.
std::vector<int> views_per_ring(const std::vector<double>& elevations_deg, int total) {
  std::vector<double> weight;
  double sum = 0.0;
  for (double e : elevations_deg) sum += weight.emplace_back(std::cos(e * kDeg));
  std::vector<int> count(weight.size());
  std::vector<std::pair<double, size_t>> remainder;
  int assigned = 0;
  for (size_t i = 0; i < weight.size(); ++i) {
    const double exact = total * weight[i] / sum;
    count[i] = static_cast<int>(std::floor(exact));
    assigned += count[i];
    remainder.emplace_back(exact - count[i], i);
  }
  std::sort(remainder.begin(), remainder.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  for (size_t k = 0; assigned < total; ++k, ++assigned) ++count[remainder[k % remainder.size()].second];
  return count;
}

Pose camera_pose(const DomeConfig& c, double elevation_deg, double azimuth_deg, double distance) {
  const double e = elevation_deg * kDeg, a = azimuth_deg * kDeg;
  const Eigen::Vector3d dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Eigen::Vector3d eye = c.target_mm + distance * dir;
  // Image "up" is world +z for inclined views (the baseline stays horizontal, as with a camera on
  // a robot flange); straight above the bin it is world +y.
  const Eigen::Vector3d up = elevation_deg > 89.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  Pose pose = look_at(eye, c.target_mm, up);
  // Turn the camera about its centre so the target lies along target_direction: R_c maps the
  // desired direction onto the optical axis (R_new^T (target - eye) is parallel to the direction).
  const Eigen::Vector3d wanted = Eigen::Vector3d(c.target_direction.x(), c.target_direction.y(), 1.0).normalized();
  const Eigen::Matrix3d r_c = Eigen::Quaterniond::FromTwoVectors(wanted, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.linear() = pose.linear() * r_c;
  return pose;
}

}  // namespace

DomeConfig DomeConfig::full_bin() { return {}; }

DomeConfig DomeConfig::low_bin() {
  DomeConfig c;
  c.num_views = 42;
  c.min_elevation_deg = 65.0;
  c.num_rings = 5;
  return c;
}

void DomeConfig::validate() const {
  require(num_views >= 1, "the dome needs at least one view", "num_views",
          "use all or a positive number of views");
  require(num_rings >= 1, "the dome needs at least one ring", "num_rings", "use 1 or more");
  require(min_elevation_deg > 0.0 && min_elevation_deg < max_elevation_deg && max_elevation_deg <= 90.0,
          "elevations must satisfy 0 < min < max <= 90 degrees", "min/max_elevation_deg",
          "use for example 45 and 90");
  require(min_distance_mm > 0.0 && min_distance_mm <= max_distance_mm,
          "distances must satisfy 0 < min <= max", "min/max_distance_mm", "use for example 400 and 520");
  require(pose_noise_translation_mm >= 0.0 && pose_noise_rotation_deg >= 0.0,
          "pose noise must be >= 0", "pose_noise_*", "use 0 to switch it off");
}

std::vector<DomeView> make_dome(const DomeConfig& c) {
  c.validate();
  std::vector<DomeView> views;
  const double mid = 0.5 * (c.min_distance_mm + c.max_distance_mm);
  DomeView top;
  top.elevation_deg = c.max_elevation_deg;
  top.distance_mm = mid;
  top.top_centre = true;
  top.T_world_camera = camera_pose(c, top.elevation_deg, 0.0, mid);
  views.push_back(top);
  // Rings from just below the top down to the lowest elevation, evenly spaced (the top view is
  // one step above the first ring).
  std::vector<double> elevations;
  const double step = (c.max_elevation_deg - c.min_elevation_deg) / c.num_rings;
  for (int r = 0; r < c.num_rings; ++r) elevations.push_back(c.max_elevation_deg - step * (r + 1));
  const std::vector<int> counts = views_per_ring(elevations, c.num_views - 1);
  // Distances cycle near / middle / far / middle along each ring: the robot moves in and out
  // while it circles, covering 400-520 mm.
  const double cycle[4] = {c.min_distance_mm, mid, c.max_distance_mm, mid};
  double azimuth = 0.0;
  for (size_t r = 0; r < elevations.size(); ++r) {
    const int n = counts[r];
    if (n == 0) continue;
    const double direction = r % 2 == 0 ? 1.0 : -1.0;  // serpentine: alternate the sense
    const double spacing = 360.0 / n;
    for (int k = 0; k < n; ++k) {
      DomeView v;
      v.elevation_deg = elevations[r];
      v.azimuth_deg = std::fmod(azimuth + direction * spacing * k + 720.0, 360.0);
      v.distance_mm = cycle[static_cast<size_t>(k) % 4];
      v.T_world_camera = camera_pose(c, v.elevation_deg, v.azimuth_deg, v.distance_mm);
      views.push_back(v);
    }
    azimuth = std::fmod(azimuth + direction * spacing * (n - 1) + 720.0, 360.0);  // next ring starts here
  }
  std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 0x5EED);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i < views.size(); ++i) {
    DomeView& v = views[i];
    v.name = "view_" + std::to_string(i);
    v.T_world_camera_recorded = v.T_world_camera;
    if (c.pose_noise_translation_mm > 0.0 || c.pose_noise_rotation_deg > 0.0) {
      const Eigen::Vector3d w(normal(rng), normal(rng), normal(rng));
      const Eigen::Vector3d t(normal(rng), normal(rng), normal(rng));
      Pose delta = Pose::Identity();
      const double angle = w.norm() * c.pose_noise_rotation_deg * kDeg;
      if (angle > 0.0) delta.linear() = Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
      delta.translation() = t * c.pose_noise_translation_mm;
      v.T_world_camera_recorded = v.T_world_camera * delta;
    }
  }
  return views;
}

std::vector<DomeView> select_views(const std::vector<DomeView>& views, int count) {
  require(count >= 1, "the number of views must be at least 1", "count",
          "use all or a positive number");
  if (static_cast<size_t>(count) >= views.size()) return views;
  std::vector<DomeView> out;
  const double stride = static_cast<double>(views.size()) / count;
  for (int k = 0; k < count; ++k) {
    out.push_back(views[static_cast<size_t>(std::floor(k * stride))]);
    out.back().name = "view_" + std::to_string(k);
  }
  return out;
}

}  // namespace binfuse::sim
