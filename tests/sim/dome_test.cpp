#include "binfuse/sim/dome.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"

namespace binfuse::sim {
namespace {

void check_dome(const DomeConfig& c, size_t expected_views) {
  const auto views = make_dome(c);
  ASSERT_EQ(views.size(), expected_views);
  EXPECT_TRUE(views[0].top_centre);
  int tops = 0;
  for (const DomeView& v : views) {
    tops += v.top_centre ? 1 : 0;
    const Eigen::Vector3d eye = v.T_world_camera.translation();
    const Eigen::Vector3d to_target = c.target_mm - eye;
    // Independent check of the geometry: distance and elevation from the camera position.
    EXPECT_NEAR(to_target.norm(), v.distance_mm, 1e-9);
    EXPECT_GE(v.distance_mm, c.min_distance_mm - 1e-9);
    EXPECT_LE(v.distance_mm, c.max_distance_mm + 1e-9);
    const double elevation = std::asin(-to_target.z() / to_target.norm()) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(elevation, v.elevation_deg, 1e-6);
    EXPECT_GE(elevation, c.min_elevation_deg - 1e-6);
    // The target appears at the configured image position: its camera-frame direction is
    // (target_direction, 1) up to scale.
    const Eigen::Vector3d in_camera = v.T_world_camera.linear().transpose() * to_target;
    EXPECT_GT(in_camera.z(), 0.0);
    EXPECT_NEAR(in_camera.x() / in_camera.z(), c.target_direction.x(), 1e-9);
    EXPECT_NEAR(in_camera.y() / in_camera.z(), c.target_direction.y(), 1e-9);
    EXPECT_TRUE(v.T_world_camera.isApprox(v.T_world_camera_recorded));
  }
  EXPECT_EQ(tops, 1);
  // Robot-like sweep: consecutive views on a ring are neighbours (no jump across the dome).
  for (size_t i = 2; i < views.size(); ++i)
    if (views[i].elevation_deg == views[i - 1].elevation_deg) {
      const double d = (views[i].T_world_camera.translation() - views[i - 1].T_world_camera.translation()).norm();
      EXPECT_LT(d, 220.0) << views[i].name;
    }
}

TEST(Dome, FullBinHas88ViewsOver45To90Degrees) { check_dome(DomeConfig::full_bin(), 88); }
TEST(Dome, LowBinHas42ViewsOver65To90Degrees) { check_dome(DomeConfig::low_bin(), 42); }

TEST(Dome, PoseNoiseIsSmallDeterministicAndOnlyOnTheRecordedPose) {
  DomeConfig c = DomeConfig::full_bin();
  c.pose_noise_translation_mm = 0.15;
  c.pose_noise_rotation_deg = 0.02;
  c.seed = 7;
  const auto a = make_dome(c), b = make_dome(c);
  const auto clean = make_dome(DomeConfig::full_bin());
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].T_world_camera.isApprox(clean[i].T_world_camera));
    EXPECT_TRUE(a[i].T_world_camera_recorded.isApprox(b[i].T_world_camera_recorded));
    const double dt = (a[i].T_world_camera_recorded.translation() - a[i].T_world_camera.translation()).norm();
    EXPECT_LT(dt, 1.5);
    sum += dt;
  }
  EXPECT_GT(sum / static_cast<double>(a.size()), 0.05);
}

TEST(Dome, SelectKeepsTopViewAndRenames) {
  const auto all = make_dome(DomeConfig::full_bin());
  const auto twelve = select_views(all, 12);
  ASSERT_EQ(twelve.size(), 12u);
  EXPECT_TRUE(twelve[0].top_centre);
  EXPECT_EQ(twelve[11].name, "view_11");
  EXPECT_EQ(select_views(all, 500).size(), 88u);
  EXPECT_THROW(select_views(all, 0), Error);
  DomeConfig bad;
  bad.num_views = 0;
  EXPECT_THROW(make_dome(bad), Error);
}

}  // namespace
}  // namespace binfuse::sim
