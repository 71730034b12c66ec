#include "binfuse/sim/mesh_builder.h"

#include <gtest/gtest.h>

#include <numbers>

namespace binfuse::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(MeshBuilder, BoxIsClosedWithAnalyticVolume) {
  const Mesh box = make_box({10, 20, 30});
  EXPECT_TRUE(mesh_topology(box).closed());
  EXPECT_NEAR(signed_volume(box), 6000.0, 1e-6);
  EXPECT_NEAR(box.surface_area(), 2 * (200 + 300 + 600), 1e-6);
}

TEST(MeshBuilder, RevolvedCylinderMatchesInscribedPrismVolume) {
  const int n = 64;
  const Mesh cyl = make_revolved({{0, 0}, {5, 0}, {5, 10}, {0, 10}}, n);
  EXPECT_TRUE(mesh_topology(cyl).closed());
  // Regular n-gon of circumradius 5 times height 10.
  const double expected = 0.5 * n * 25.0 * std::sin(2 * kPi / n) * 10.0;
  EXPECT_NEAR(signed_volume(cyl), expected, 1e-3);
}

TEST(MeshBuilder, ClosedLoopTubeAndTorus) {
  const int n = 48;
  const Mesh tube = make_revolved({{3, 0}, {5, 0}, {5, 10}, {3, 10}}, n, true);
  EXPECT_TRUE(mesh_topology(tube).closed());
  const double ngon = 0.5 * n * std::sin(2 * kPi / n);
  EXPECT_NEAR(signed_volume(tube), ngon * (25.0 - 9.0) * 10.0, 1e-3);
  const Mesh torus = make_torus(10, 2, 96, 48);
  EXPECT_TRUE(mesh_topology(torus).closed());
  EXPECT_NEAR(signed_volume(torus), 2 * kPi * kPi * 10 * 4, 0.01 * 2 * kPi * kPi * 40);
}

TEST(MeshBuilder, PrismWithHoleIsClosed) {
  const Mesh ring = make_prism(circle_points(10, 32), -1, 1, circle_points(4, 32));
  EXPECT_TRUE(mesh_topology(ring).closed());
  const double ngon = 0.5 * 32 * std::sin(2 * kPi / 32);
  EXPECT_NEAR(signed_volume(ring), ngon * (100 - 16) * 2, 1e-3);
}

TEST(MeshBuilder, TopologyDetectsOpenMesh) {
  Mesh m = make_box({1, 1, 1});
  m.triangles.pop_back();
  EXPECT_FALSE(mesh_topology(m).closed());
  EXPECT_GT(mesh_topology(m).open_edges, 0u);
}

}  // namespace
}  // namespace binfuse::sim
