// Integration (issue 6): on a scene with injected outlier depths, the PSDF with the geometric
// sigma as tau leaves fewer mesh vertices far from the exact surface than TSDF, and its surface is
// at least as accurate where both have one.
#include <gtest/gtest.h>

#include <random>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/geometry/geometric_uncertainty.h"

namespace binfuse::fusion {
namespace {

struct Accuracy {
  size_t vertices = 0;
  size_t far = 0;      // farther than 2 mm from the exact surface
  double mean_inlier_mm = 0.0;
};

Accuracy accuracy(const Mesh& mesh, const AnalyticScene& truth) {
  Accuracy a;
  a.vertices = mesh.num_vertices();
  double sum = 0.0;
  size_t inliers = 0;
  for (const auto& v : mesh.vertices) {
    const double d = std::abs(truth.signed_distance(v.cast<double>()));
    if (d > 2.0) {
      ++a.far;
    } else {
      sum += d;
      ++inliers;
    }
  }
  a.mean_inlier_mm = inliers > 0 ? sum / double(inliers) : 0.0;
  return a;
}

TEST(PsdfOutliers, FewerFarVerticesThanTsdf) {
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const Camera camera = StereoRig::ensenso_default().left.scaled(0.5);
  const auto poses = dome_poses(8, {0, 0, 0}, 450.0, 50.0);
  GridConfig grid_config{1.0, 8};
  IntegrationConfig integration;
  integration.truncation_mm = 3.0;
  PsdfConfig psdf;
  psdf.truncation_mm = 3.0;
  geometry::GeometricUncertaintyConfig geo;
  geo.direction = geometry::SigmaDirection::depth;
  SparseGrid<TsdfVoxel> tsdf(grid_config);
  SparseGrid<PsdfVoxel> ours(grid_config);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t i = 0; i < poses.size(); ++i) {
    DepthImage depth = scene.render_depth(camera, poses[i], {0.2, i + 1});
    // 3% of the pixels get a wrong depth 4-25 mm in front of or behind the truth.
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u)
        if (depth(v, u) > 0.0f && unit(rng) < 0.03) {
          const double offset = (4.0 + 21.0 * unit(rng)) * (unit(rng) < 0.5 ? -1.0 : 1.0);
          depth(v, u) = static_cast<float>(depth(v, u) + offset);
        }
    integrate(tsdf, depth, camera, poses[i], integration, TsdfPolicy{});
    const FloatImage sigma = geometry::geometric_uncertainty(depth, camera, geo).sigma_mm;
    const FloatImage pi(depth.size(), 0.8f);
    integrate(ours, depth, camera, poses[i], integration, PsdfPolicy(psdf, sigma, pi));
  }
  const Accuracy t = accuracy(extract_mesh(tsdf, TsdfSurface{1.0f}), scene);
  const Accuracy p = accuracy(extract_mesh(ours, PsdfSurface{0.5f, 0.5f}), scene);
  std::cout << "TSDF: " << t.vertices << " vertices, " << t.far << " far, mean " << t.mean_inlier_mm
            << " mm; PSDF: " << p.vertices << " vertices, " << p.far << " far, mean " << p.mean_inlier_mm << " mm\n";
  ASSERT_GT(t.far, 100u);
  EXPECT_LT(p.far, t.far / 4);
  EXPECT_GT(p.vertices, t.vertices / 4);  // the PSDF still reconstructs the scene
  EXPECT_LT(p.mean_inlier_mm, t.mean_inlier_mm);
}

}  // namespace
}  // namespace binfuse::fusion
