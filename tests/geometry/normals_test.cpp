// Tests of geometry/normals: PCA normals against analytic surfaces.
#include "binfuse/geometry/normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "binfuse/core/error.h"

namespace binfuse::geometry {
namespace {

TEST(Normals, SphereNormalsAreRadialAndFaceTheViewpoint) {
  // The hemisphere of a sphere facing a viewpoint on its +z side.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d centre(10, -5, 200);
  const double radius = 30;
  std::vector<Eigen::Vector3f> pts;
  while (pts.size() < 4000) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    if (d.z() < 0.2) continue;
    pts.push_back((centre + radius * d).cast<float>());
  }
  const Eigen::Vector3d viewpoint(0, 0, 400);
  std::vector<Eigen::Vector3f> normals;
  const auto stats = estimate_normals(pts, viewpoint, {16, 0.0}, normals);
  EXPECT_EQ(stats.degenerate, 0u);
  double worst = 1;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d radial = (pts[i].cast<double>() - centre).normalized();
    worst = std::min(worst, normals[i].cast<double>().dot(radial));
    EXPECT_NEAR(normals[i].norm(), 1.0f, 1e-5f);
  }
  EXPECT_GT(worst, std::cos(5.0 * M_PI / 180.0));  // within 5 degrees everywhere, right sign
}

TEST(Normals, OrientationFollowsTheViewpoint) {
  std::vector<Eigen::Vector3f> pts;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) pts.emplace_back(static_cast<float>(i), static_cast<float>(j), 0.01f * static_cast<float>(i * j % 3));
  PointCloud cloud;
  cloud.points = pts;
  estimate_normals(cloud, Eigen::Vector3d(5, 5, 100));
  ASSERT_TRUE(cloud.has_normals());
  for (const auto& n : cloud.normals) EXPECT_GT(n.z(), 0.99f);
  estimate_normals(cloud, Eigen::Vector3d(5, 5, -100));
  for (const auto& n : cloud.normals) EXPECT_LT(n.z(), -0.99f);
}

TEST(Normals, DegenerateNeighbourhoodsFaceTheViewpoint) {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 30; ++i) line.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
  std::vector<Eigen::Vector3f> normals;
  const auto stats = estimate_normals(line, Eigen::Vector3d(0, 0, 10), {8, 0.0}, normals);
  EXPECT_EQ(stats.degenerate, 30u);
  EXPECT_NEAR(normals[0].z(), 1.0f, 1e-6f);
  // A radius limit that leaves fewer than 3 points is degenerate too.
  std::vector<Eigen::Vector3f> sparse;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) sparse.emplace_back(static_cast<float>(10 * i), static_cast<float>(10 * j), 0.0f);
  EXPECT_EQ(estimate_normals(sparse, Eigen::Vector3d(0, 0, 10), {8, 5.0}, normals).degenerate, 25u);
  EXPECT_EQ(estimate_normals(sparse, Eigen::Vector3d(0, 0, 10), {8, 0.0}, normals).degenerate, 0u);
  EXPECT_THROW(estimate_normals(sparse, Eigen::Vector3d::Zero(), {2, 0.0}, normals), Error);
  EXPECT_THROW(estimate_normals(sparse, Eigen::Vector3d::Zero(), {8, -1.0}, normals), Error);
}

}  // namespace
}  // namespace binfuse::geometry
