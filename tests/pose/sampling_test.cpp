// Diameter, surface sampling and voxel subsampling against brute force and analytic shapes.
#include "binfuse/pose/sampling.h"

#include <gtest/gtest.h>

#include <random>

#include "binfuse/core/error.h"

namespace binfuse::pose {
namespace {

Mesh unit_square(float size) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {size, 0, 0}, {size, size, 0}, {0, size, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(Sampling, DiameterEqualsBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  std::vector<Eigen::Vector3f> pts(700);
  for (auto& p : pts) p = {u(rng), 0.3f * u(rng), 0.1f * u(rng)};
  double brute = 0.0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) brute = std::max(brute, (pts[i].cast<double>() - pts[j].cast<double>()).norm());
  EXPECT_NEAR(point_set_diameter(pts), brute, 1e-9);
  EXPECT_EQ(point_set_diameter(std::vector<Eigen::Vector3f>{{1, 2, 3}}), 0.0);
}

TEST(Sampling, SurfaceSamplesCoverTheAreaWithTheTriangleNormal) {
  const PointCloud s = sample_mesh_surface(unit_square(20.0f), 1.0);
  EXPECT_NEAR(static_cast<double>(s.size()), 400.0, 1.0);  // area / spacing^2
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s.points[i].z(), 0.0f, 1e-6f);
    EXPECT_GE(s.points[i].x(), 0.0f);
    EXPECT_LE(s.points[i].x(), 20.0f);
    EXPECT_NEAR(s.normals[i].z(), 1.0f, 1e-6f);
  }
  EXPECT_THROW(sample_mesh_surface(Mesh{}, 1.0), Error);
}

TEST(Sampling, VoxelSubsampleKeepsBothFacesOfAThinSheet) {
  // Two faces 0.5 mm apart with opposite normals, voxels of 2 mm: one point per face and voxel.
  PointCloud c;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 40; ++y) {
      c.points.emplace_back(0.1f * static_cast<float>(x) + 0.05f, 0.1f * static_cast<float>(y) + 0.05f, 0.2f);
      c.normals.emplace_back(0, 0, 1);
      c.points.emplace_back(0.1f * static_cast<float>(x) + 0.05f, 0.1f * static_cast<float>(y) + 0.05f, 0.7f);
      c.normals.emplace_back(0, 0, -1);
    }
  VoxelSubsampleConfig vc;
  vc.voxel_mm = 2.0;
  const PointCloud s = voxel_subsample(c, vc);
  ASSERT_EQ(s.size(), 8u);  // 2 x 2 voxels, 2 faces each
  int up = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    up += s.normals[i].z() > 0.0f;
    EXPECT_NEAR(s.points[i].z(), s.normals[i].z() > 0.0f ? 0.2f : 0.7f, 1e-5f);
  }
  EXPECT_EQ(up, 4);
  c.normals.clear();  // without normals the faces merge
  EXPECT_EQ(voxel_subsample(c, vc).size(), 4u);
}

TEST(Sampling, MinClusterFractionMergesScatteredNormalsButNotASecondFace) {
  // One 2 mm voxel: 8 points of a face with normal +z, 1 whose normal is 40 degrees off (scatter),
  // and 3 of a face with normal -z (a second surface).
  PointCloud c;
  for (int i = 0; i < 8; ++i) {
    c.points.emplace_back(0.2f * static_cast<float>(i) + 0.1f, 0.5f, 0.5f);
    c.normals.emplace_back(0, 0, 1);
  }
  const float a = 40.0f * 3.14159265f / 180.0f;
  c.points.emplace_back(1.0f, 1.0f, 0.5f);
  c.normals.emplace_back(std::sin(a), 0.0f, std::cos(a));
  for (int i = 0; i < 3; ++i) {
    c.points.emplace_back(0.5f * static_cast<float>(i) + 0.1f, 1.5f, 1.5f);
    c.normals.emplace_back(0, 0, -1);
  }
  VoxelSubsampleConfig vc;
  vc.voxel_mm = 2.0;
  EXPECT_EQ(voxel_subsample(c, vc).size(), 3u);  // every cluster kept
  vc.min_cluster_fraction = 0.2;  // 1 / 12 < 0.2 <= 3 / 12
  const PointCloud s = voxel_subsample(c, vc);
  ASSERT_EQ(s.size(), 2u);
  // The scattered point joined the +z face (nearest mean normal): its mean is over 9 points.
  const int up = s.normals[0].z() > 0.0f ? 0 : 1;
  EXPECT_NEAR(s.points[static_cast<size_t>(up)].x(), (0.1f + 0.3f + 0.5f + 0.7f + 0.9f + 1.1f + 1.3f + 1.5f + 1.0f) / 9.0f, 1e-5f);
  EXPECT_NEAR(s.points[static_cast<size_t>(1 - up)].z(), 1.5f, 1e-6f);
  vc.min_cluster_fraction = 0.3;  // 3 / 12 < 0.3: the -z face joins too (nearest kept cluster)
  EXPECT_EQ(voxel_subsample(c, vc).size(), 1u);
  vc.min_cluster_fraction = 1.5;
  EXPECT_THROW(voxel_subsample(c, vc), Error);
}

}  // namespace
}  // namespace binfuse::pose
