#include "binfuse/fusion/incidence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {
namespace {

// 0.17 mm pixels at 400 mm, finer than the 0.5 mm voxels (the nearest pixel's depth then differs
// from the voxel's own ray by at most 0.1 mm on the 50-degree plane).
const Camera kCamera{2400.0, 2400.0, 159.5, 127.5, 320, 256, 1.0};

// The plane z = z0 + x tan(alpha) in the camera frame, rendered exactly: along the ray
// (x', y', 1), x' = (u - cx) / fx, the depth is z0 / (1 - x' tan(alpha)).
DepthImage tilted_plane(double z0, double alpha) {
  DepthImage d(kCamera.height, kCamera.width);
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u)
      d(v, u) = static_cast<float>(z0 / (1.0 - (u - kCamera.cx) / kCamera.fx * std::tan(alpha)));
  return d;
}

// The 50-degree plane at 400 mm, its exact Euclidean signed distance, and one view of it fused
// with t = 2 mm and the given distance (0.5 mm voxels, incidence clamp at 89 degrees).
const double kAlpha = 50.0 * std::numbers::pi / 180.0;

double plane_distance(const Eigen::Vector3f& p) {
  const Eigen::Vector3d n = Eigen::Vector3d(-std::tan(kAlpha), 0.0, 1.0).normalized();
  return n.dot(Eigen::Vector3d(0, 0, 400.0) - p.cast<double>());
}

SparseGrid<TsdfVoxel> fuse_plane(SdfDistance kind) {
  SparseGrid<TsdfVoxel> grid(GridConfig{0.5, 8});
  IntegrationConfig config;
  config.truncation_mm = 2.0;
  config.distance = kind;
  config.max_incidence_deg = 89.0;
  integrate(grid, tilted_plane(400.0, kAlpha), kCamera, Pose::Identity(), config, TsdfPolicy{});
  return grid;
}

TEST(Incidence, CosineOfATiltedPlaneIsTheAngleBetweenRayAndNormal) {
  const double alpha = 50.0 * std::numbers::pi / 180.0;
  const FloatImage c = incidence_cosine(tilted_plane(400.0, alpha), kCamera, 89.0);
  const Eigen::Vector3d n = Eigen::Vector3d(-std::tan(alpha), 0.0, 1.0).normalized();
  double worst = 0.0;
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      const Eigen::Vector3d r = Eigen::Vector3d((u - kCamera.cx) / kCamera.fx, (v - kCamera.cy) / kCamera.fy, 1.0).normalized();
      worst = std::max(worst, std::abs(c(v, u) - std::abs(n.dot(r))));
    }
  EXPECT_LT(worst, 1e-4);
  // Clamp, holes and nonsense.
  const FloatImage clamped = incidence_cosine(tilted_plane(400.0, alpha), kCamera, 30.0);
  EXPECT_NEAR(clamped(128, 160), std::cos(30.0 * std::numbers::pi / 180.0), 1e-6);
  DepthImage holes(kCamera.height, kCamera.width, 0.0f);
  holes(10, 10) = 400.0f;  // no neighbour: F is left as it is
  EXPECT_EQ(incidence_cosine(holes, kCamera, 75.0)(10, 10), 1.0f);
  EXPECT_THROW(incidence_cosine(holes, kCamera, 90.0), Error);
  EXPECT_THROW(sdf_distance_from_string("euclid", "--sdf-distance"), Error);
  EXPECT_EQ(sdf_distance_from_string("incidence", "x"), SdfDistance::incidence);
  EXPECT_EQ(sdf_distance_from_string("incidence-projective-band", "x"), SdfDistance::incidence_projective_band);
  for (const SdfDistance d : {SdfDistance::projective, SdfDistance::incidence, SdfDistance::incidence_projective_band})
    EXPECT_EQ(sdf_distance_from_string(to_string(d), "x"), d);
}

TEST(Incidence, ScaledDistanceIsEuclideanWhereTheProjectiveOneIsLonger) {
  // One view of a plane tilted by 50 degrees: the TSDF of every updated voxel against the exact
  // Euclidean signed distance to the plane. The projective F is d / cos(theta) (up to 1.56x here),
  // the incidence-scaled F is d.
  for (const SdfDistance kind : {SdfDistance::projective, SdfDistance::incidence}) {
    const SparseGrid<TsdfVoxel> grid = fuse_plane(kind);
    double worst = 0.0, worst_ratio = 0.0;
    size_t checked = 0;
    for (size_t slot = 0; slot < grid.num_blocks(); ++slot) {
      const TsdfVoxel* block = grid.block(slot);
      const BlockIndex b = grid.block_indices()[slot];
      for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
          for (int x = 0; x < 8; ++x) {
            const TsdfVoxel& vox = block[grid.local_index(x, y, z)];
            const Eigen::Vector3f c = grid.voxel_centre(b * 8 + VoxelIndex(x, y, z));
            const double d = plane_distance(c);
            // Voxels well inside the band, away from the image border.
            if (vox.weight == 0.0f || std::abs(d) > 0.8 || std::abs(d) < 0.2 || std::abs(c.x()) > 20.0f ||
                std::abs(c.y()) > 16.0f)
              continue;
            ++checked;
            worst = std::max(worst, std::abs(vox.sdf - d));
            worst_ratio = std::max(worst_ratio, vox.sdf / d);
          }
    }
    ASSERT_GT(checked, 1000u);
    if (kind == SdfDistance::incidence) {
      EXPECT_LT(worst, 0.12) << "incidence-scaled F is the Euclidean distance";
    } else {
      EXPECT_GT(worst_ratio, 1.4) << "projective F is longer by 1 / cos(theta)";
    }
  }
}

TEST(Incidence, TheBandOnTheProjectiveDistanceStopsAtTBehindTheSurfaceAlongTheRay) {
  // The 50-degree plane, t = 2 mm. The band tested on F cos(theta) lets the view update voxels up
  // to t behind the plane (Euclidean), i.e. t / cos(theta) = 3.1 mm along the ray; tested on F it
  // stops at t along the ray, t cos(theta) = 1.29 mm (1.20-1.36 over the rays checked) behind the
  // plane. Where both update a voxel they store the same scaled F.
  const SparseGrid<TsdfVoxel> scaled = fuse_plane(SdfDistance::incidence);
  const SparseGrid<TsdfVoxel> banded = fuse_plane(SdfDistance::incidence_projective_band);
  double deepest_scaled = 0.0, deepest_banded = 0.0;
  size_t both = 0, differ = 0;
  for (size_t slot = 0; slot < scaled.num_blocks(); ++slot) {
    const BlockIndex b = scaled.block_indices()[slot];
    const TsdfVoxel* a = scaled.block(slot);
    const TsdfVoxel* c = banded.find_block(b);
    for (int z = 0; z < 8; ++z)
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
          const Eigen::Vector3f p = scaled.voxel_centre(b * 8 + VoxelIndex(x, y, z));
          if (std::abs(p.x()) > 20.0f || std::abs(p.y()) > 16.0f) continue;
          const size_t i = scaled.local_index(x, y, z);
          const double d = plane_distance(p);
          if (a[i].weight > 0.0f) deepest_scaled = std::min(deepest_scaled, d);
          if (c != nullptr && c[i].weight > 0.0f) {
            deepest_banded = std::min(deepest_banded, d);
            if (a[i].weight > 0.0f) ++both, differ += a[i].sdf != c[i].sdf;
          }
        }
  }
  EXPECT_LT(deepest_scaled, -1.8);
  EXPECT_GT(deepest_banded, -1.45);
  EXPECT_LT(deepest_banded, -1.1);
  EXPECT_GT(both, 1000u);
  EXPECT_EQ(differ, 0u);
}

}  // namespace
}  // namespace binfuse::fusion
