// Issue 6's acceptance test on a simulated scene: a bin of polished-steel gears, whose mirror
// reflections give the raw depth false matches for the same physical reason as on the real
// Ensenso. Fused with TSDF and with the PSDF, the PSDF mesh has fewer vertices farther than 2 mm
// from the exact surface (SPEC §9 evaluation, exact closest points).
#include <gtest/gtest.h>

#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/sim/generator.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

TEST(PsdfOutliersSimulated, FewerFarVerticesThanTsdfOnAGlossyBin) {
  test::TempDir dir;
  sim::SimulationConfig sc;
  sc.out_dir = dir.path();
  sc.object = "Gear";
  sc.bin = "full";
  sc.views = 8;
  sc.scale = 0.25;
  sc.seed = 21;
  const auto summary = sim::simulate(sc);
  const io::RobiScene scene = io::read_robi_scene(summary.front().scene_dir);
  SceneEvaluationConfig c;
  c.methods = {fusion::FusionMethod::Tsdf, fusion::FusionMethod::Psdf};
  c.fusion.grid.voxel_size_mm = 1.5;
  c.fusion.integration.truncation_mm = 4.5;
  c.fusion.sigma_threshold_mm = 1.5;
  c.fusion.inlier_threshold = 0.5;
  c.truth.sample_spacing_mm = 0.75;
  const SceneEvaluation e = evaluate_scene(scene, c);
  ASSERT_EQ(e.methods.size(), 2u);
  const SurfaceMetrics& tsdf = e.methods[0].metrics;
  const SurfaceMetrics& psdf = e.methods[1].metrics;
  ASSERT_GT(tsdf.outliers, 100u) << "the glossy bin should give TSDF outliers";
  EXPECT_LT(psdf.outliers, tsdf.outliers / 2);
  EXPECT_LT(psdf.outlier_pct_of_vertices, tsdf.outlier_pct_of_vertices);
  EXPECT_LT(psdf.mean_distance_mm, tsdf.mean_distance_mm);
}

}  // namespace
}  // namespace binfuse::eval
