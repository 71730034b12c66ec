// sweep_scene against evaluate_scene, the protocol of the test split: the same volumes meshed
// under one gate must give the same metrics.
#include <gtest/gtest.h>

#include "binfuse/eval/gate_sweep.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/sim/generator.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

void expect_same(const SurfaceMetrics& a, const SurfaceMetrics& b) {
  EXPECT_EQ(a.reconstructed_vertices, b.reconstructed_vertices);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.outliers, b.outliers);
  EXPECT_EQ(a.truth_samples_reached, b.truth_samples_reached);
  EXPECT_NEAR(a.mean_distance_mm, b.mean_distance_mm, 1e-9);
}

TEST(GateSweepScene, EveryPointEqualsEvaluatingThatMethodAndGate) {
  test::TempDir dir;
  sim::SimulationConfig sc;
  sc.out_dir = dir.path();
  sc.object = "Gear";
  sc.bin = "full";
  sc.views = 3;
  sc.scale = 0.25;
  sc.seed = 41;
  const io::RobiScene scene = io::read_robi_scene(sim::simulate(sc).front().scene_dir);
  GateSweepConfig g;
  g.fusion.grid.voxel_size_mm = 1.5;
  g.fusion.integration.truncation_mm = 4.5;
  g.kappas = {5, 20};
  g.sigma_thresholds_mm = {1.5};
  g.inlier_thresholds = {0.3, 0.5};
  g.truth.sample_spacing_mm = 0.75;
  const SceneSweep s = sweep_scene(scene, "Gear_Scene_1", g);
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_DOUBLE_EQ(s.points[3].kappa, 20.0);
  EXPECT_DOUBLE_EQ(s.points[3].inlier_threshold, 0.5);

  SceneEvaluationConfig c;
  c.methods = {fusion::FusionMethod::Tsdf, fusion::FusionMethod::TsdfWthr, fusion::FusionMethod::Psdf};
  c.fusion = g.fusion;
  c.fusion.psdf.kappa = 20;
  c.fusion.sigma_threshold_mm = 1.5;
  c.fusion.inlier_threshold = 0.5;
  c.truth = g.truth;
  const SceneEvaluation e = evaluate_scene(scene, c);
  ASSERT_EQ(e.methods.size(), 3u);
  expect_same(s.reference_tsdf, e.methods[0].metrics);
  expect_same(s.reference_tsdf_wthr, e.methods[1].metrics);
  expect_same(s.points[3].metrics, e.methods[2].metrics);
  EXPECT_NE(s.points[2].metrics.reconstructed_vertices, s.points[3].metrics.reconstructed_vertices);
}

}  // namespace
}  // namespace binfuse::eval
