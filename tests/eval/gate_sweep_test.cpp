// choose_gate's rule in tiers on hand-made sweeps (pooled numbers computed by hand), and the
// scene-sweep JSON round trip.
#include "binfuse/eval/gate_sweep.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::eval {
namespace {

// Metrics of one scene from counts: mean distance d over `inliers`, `outliers`, and `reached` of
// `samples` truth samples.
SurfaceMetrics metrics(size_t inliers, double d, size_t outliers, size_t reached, size_t samples = 1000) {
  SurfaceMetrics m;
  m.inliers = inliers;
  m.outliers = outliers;
  m.evaluated_vertices = inliers + outliers;
  m.reconstructed_vertices = m.evaluated_vertices;
  m.truth_samples = samples;
  m.truth_samples_reached = reached;
  m.mean_distance_mm = d;
  return m;
}

SceneSweep scene(const std::string& id, std::vector<SurfaceMetrics> gates) {
  SceneSweep s;
  s.scene = id;
  s.reference_tsdf_wthr = metrics(100, 0.4, 10, 800);  // completeness 80 %, outliers 1 %
  s.reference_tsdf = metrics(100, 0.6, 50, 900);       // outliers 5 %
  const double pis[] = {0.3, 0.5, 0.7};
  for (size_t i = 0; i < gates.size(); ++i) s.points.push_back({5.0, 1.0, pis[i], gates[i]});
  return s;
}

TEST(GateSweep, PoolsOverScenesByCounts) {
  // Scene A: 100 inliers at 0.2 mm; B: 300 at 0.4 mm -> (20 + 120) / 400 = 0.35 mm.
  const PooledMetrics p = pool_metrics({metrics(100, 0.2, 10, 500), metrics(300, 0.4, 30, 700)});
  EXPECT_DOUBLE_EQ(p.mean_distance_mm, 0.35);
  EXPECT_DOUBLE_EQ(p.outlier_pct, 2.0);         // 40 / 2000
  EXPECT_DOUBLE_EQ(p.completeness_pct, 60.0);  // 1200 / 2000
  EXPECT_TRUE(std::isnan(pool_metrics({metrics(0, 0.0, 0, 0)}).mean_distance_mm));
}

TEST(GateSweep, TierZeroTakesTheMostAccurateGateThatKeepsWthrsSurfaceAndTsdfsOutliers) {
  // W_thr: 80 % complete, 1 % outliers; TSDF: 5 % outliers.
  const GateChoice c = choose_gate({scene("A", {metrics(100, 0.30, 40, 850),    // tier 0, 0.30 mm
                                                metrics(100, 0.25, 45, 810),    // tier 0, 0.25 mm: chosen
                                                metrics(100, 0.10, 5, 500)})}); // most accurate, 50 %: no
  EXPECT_EQ(c.tier, 0);
  EXPECT_DOUBLE_EQ(c.gate.inlier_threshold, 0.5);
  EXPECT_DOUBLE_EQ(c.reference_tsdf_wthr.completeness_pct, 80.0);
  EXPECT_DOUBLE_EQ(c.reference_tsdf.outlier_pct, 5.0);
  ASSERT_EQ(c.sweep.size(), 3u);
  EXPECT_DOUBLE_EQ(c.sweep[1].second.mean_distance_mm, 0.25);
  const nlohmann::json j = c.to_json();
  EXPECT_EQ(j["sweep"].size(), 3u);
  EXPECT_EQ(j["rule"].get<std::string>(), c.rule());
}

TEST(GateSweep, LowerTiersWhenNoGateMeetsTheTargets) {
  // Tier 1: within 2 points of 80 % and outliers <= W_thr's 1 %.
  const GateChoice one = choose_gate({scene("A", {metrics(100, 0.30, 10, 790), metrics(100, 0.20, 9, 785),
                                                  metrics(100, 0.10, 5, 500)})});
  EXPECT_EQ(one.tier, 1);
  EXPECT_DOUBLE_EQ(one.gate.inlier_threshold, 0.5);
  // Tier 2: largest completeness - outlier %: 70 - 2 = 68 beats 75 - 8 = 67 and 50 - 0.5.
  const GateChoice two = choose_gate({scene("A", {metrics(100, 0.30, 80, 750), metrics(100, 0.20, 20, 700),
                                                  metrics(100, 0.10, 5, 500)})});
  EXPECT_EQ(two.tier, 2);
  EXPECT_DOUBLE_EQ(two.gate.inlier_threshold, 0.5);
}

TEST(GateSweep, RefusesNoScenesMismatchedGatesAndNoSurface) {
  EXPECT_THROW(choose_gate({}), Error);
  SceneSweep a = scene("A", {metrics(100, 0.3, 10, 800), metrics(100, 0.3, 10, 800)});
  SceneSweep b = scene("B", {metrics(100, 0.3, 10, 800)});
  EXPECT_THROW(choose_gate({a, b}), Error);
  b = a;
  b.points[1].sigma_threshold_mm = 2.0;
  EXPECT_THROW(choose_gate({a, b}), Error);
  EXPECT_THROW(choose_gate({scene("A", {metrics(0, 0.0, 0, 0)})}), Error);
}

TEST(GateSweep, SceneSweepJsonRoundTripAndMissingKeys) {
  SceneSweep a = scene("Gear_Scene_1", {metrics(100, 0.3, 10, 800), metrics(50, 0.2, 5, 600)});
  a.gates_seconds = 1.5;
  const SceneSweep b = SceneSweep::from_json(a.to_json());
  EXPECT_EQ(b.scene, a.scene);
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.points[1].metrics.truth_samples_reached, 600u);
  EXPECT_DOUBLE_EQ(b.points[1].inlier_threshold, 0.5);
  EXPECT_DOUBLE_EQ(b.gates_seconds, 1.5);
  nlohmann::json j = a.to_json();
  j.erase("reference_tsdf");
  EXPECT_THROW(SceneSweep::from_json(j), Error);
}

// A per-scene file is reused when it holds every gate of the grid, restricted to them in the
// sweep's order (bench-recon sweeps a scene again when a gate is missing, and a --no-sweep run's
// single gate is taken from a full sweep instead of replacing it).
TEST(GateSweep, ASweepServesAGridWhenItHoldsEveryGateOfIt) {
  const SceneSweep a = scene("Gear_Scene_1", {metrics(100, 0.3, 10, 800), metrics(50, 0.2, 5, 600)});  // kappa 5, sigma 1, pi 0.3 / 0.5
  const auto grid = [](std::vector<double> kappas, std::vector<double> sigmas, std::vector<double> pis) {
    GateSweepConfig g;
    g.kappas = std::move(kappas);
    g.sigma_thresholds_mm = std::move(sigmas);
    g.inlier_thresholds = std::move(pis);
    return g;
  };
  const auto same = a.on_grid(grid({5}, {1}, {0.3, 0.5}));
  ASSERT_TRUE(same.has_value());
  ASSERT_EQ(same->points.size(), 2u);
  EXPECT_EQ(same->points[1].metrics.truth_samples_reached, 600u);
  const auto reversed = a.on_grid(grid({5}, {1}, {0.5, 0.3}));  // the grid's order
  ASSERT_TRUE(reversed.has_value());
  EXPECT_DOUBLE_EQ(reversed->points[0].inlier_threshold, 0.5);
  const auto one = a.on_grid(grid({5}, {1}, {0.5}));  // a subset, as --no-sweep asks
  ASSERT_TRUE(one.has_value());
  ASSERT_EQ(one->points.size(), 1u);
  EXPECT_EQ(one->points[0].metrics.inliers, 50u);
  EXPECT_EQ(one->scene, "Gear_Scene_1");
  EXPECT_FALSE(a.on_grid(grid({5}, {1}, {0.3, 0.4, 0.5})));  // a gate missing
  EXPECT_FALSE(a.on_grid(grid({5, 40}, {1}, {0.3, 0.5})));
  EXPECT_FALSE(a.on_grid(grid({10}, {1}, {0.3})));
  EXPECT_FALSE(a.on_grid(grid({5}, {2}, {0.3})));
  EXPECT_TRUE(SceneSweep::from_json(a.to_json()).on_grid(grid({5}, {1}, {0.3, 0.5})));  // read back from its file
}

TEST(GateSweep, ConfigRefusesNonsense) {
  GateSweepConfig c;
  EXPECT_NO_THROW(c.validate());
  c.kappas = {};
  EXPECT_THROW(c.validate(), Error);
  // Fresh objects, not `c = GateSweepConfig{}`: GCC 12 warns (maybe-uninitialized) on that
  // move-assignment of MethodConfig's strings.
  GateSweepConfig pi;
  pi.inlier_thresholds = {1.0};
  EXPECT_THROW(pi.validate(), Error);
  GateSweepConfig sigma;
  sigma.sigma_thresholds_mm = {-1.0};
  EXPECT_THROW(sigma.validate(), Error);
}

}  // namespace
}  // namespace binfuse::eval
