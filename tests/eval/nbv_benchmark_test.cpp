// The view orders of bench-nbv against hand-worked examples, its per-scene JSON round trip, and the
// resume of a run from the per-scene files of its work folder.
#include "binfuse/eval/nbv_benchmark.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

TEST(NbvBenchmark, CoverageOrderTakesTheFarthestViewpointEachStep) {
  // On a line: 0 at x = 0, then x = 10, 1, 6, 3. From 0 the farthest is 10 (index 1); then the
  // point farthest from both {0, 10} is 6 (min distance 4) over 3 (3) and 1 (1); then 3 (3 from 0
  // and 6) over 1 (1).
  const std::vector<Eigen::Vector3d> c = {{0, 0, 0}, {10, 0, 0}, {1, 0, 0}, {6, 0, 0}, {3, 0, 0}};
  EXPECT_EQ(coverage_order(c, 0, 5), (std::vector<size_t>{0, 1, 3, 4, 2}));
  EXPECT_EQ(coverage_order(c, 2, 2), (std::vector<size_t>{2, 1}));
}

TEST(NbvBenchmark, OracleOrderIsTheGreedyCoverOfMeasuredSamples) {
  // View 0 measures {0, 1}; view 1 {0, 1, 2} adds 1; view 2 {3, 4, 5} adds 3; view 3 {2, 3} adds 1
  // after view 2. Greedy from 0: view 2 (3 new), then views 1 and 3 tie at 1 new: the lower index.
  // From 3 ({2, 3}): views 0, 1 and 2 all add 2 samples: the lowest index, 0.
  const std::vector<std::vector<uint32_t>> m = {{0, 1}, {0, 1, 2}, {3, 4, 5}, {2, 3}};
  EXPECT_EQ(oracle_order(m, 6, 0, 4), (std::vector<size_t>{0, 2, 1, 3}));
  EXPECT_EQ(oracle_order(m, 6, 3, 2), (std::vector<size_t>{3, 0}));
  EXPECT_EQ(oracle_order({{0}, {0, 1, 2, 3}, {4}}, 5, 0, 3), (std::vector<size_t>{0, 1, 2}));
}

TEST(NbvBenchmark, PerSceneJsonRoundTripsAndPoolsPerBin) {
  SceneNbvCurves s;
  s.scene = "Gear/Scene_2";
  s.bin = "full";
  s.views = 88;
  s.seconds = 12.5;
  auto point = [](size_t v, double c, double m) {
    CurvePoint p;
    p.views = v;
    p.metrics.completeness_pct = c;
    p.metrics.mean_distance_mm = m;
    p.metrics.outlier_pct = 1.0;
    return p;
  };
  s.curves.push_back({"nbv", 0, {0, 5}, {point(1, 10, 0.5), point(2, 30, 0.4)}});
  s.curves.push_back({"random", 1, {0, 7}, {point(1, 10, 0.5), point(2, 20, 0.6)}});
  s.curves.push_back({"random", 2, {0, 3}, {point(1, 10, 0.5), point(2, 24, 0.6)}});
  s.all_views = point(88, 80, 0.3);
  const SceneNbvCurves back = scene_nbv_curves_from_json(to_json(s), "test");
  ASSERT_EQ(back.curves.size(), 3u);
  EXPECT_EQ(back.curves[1].order, (std::vector<size_t>{0, 7}));
  EXPECT_DOUBLE_EQ(back.curves[0].points[1].metrics.completeness_pct, 30.0);
  EXPECT_DOUBLE_EQ(back.all_views.metrics.mean_distance_mm, 0.3);
  const nlohmann::json j = nbv_results_json({back}, NbvBenchmarkConfig{});
  EXPECT_DOUBLE_EQ(j["curves"]["nbv"]["full"][1]["completeness_pct"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(j["curves"]["random"]["total"][1]["completeness_pct"].get<double>(), 22.0);  // mean of 20, 24
  EXPECT_NEAR(j["curves"]["random"]["total"][1]["completeness_pct_sd"].get<double>(), 2.8284271, 1e-6);
  EXPECT_TRUE(j["curves"]["nbv"]["low"].empty());
  EXPECT_TRUE(j["curves"]["nbv"]["full"][0]["detection_pct"].is_null());
  EXPECT_DOUBLE_EQ(j["all_views"]["total"]["completeness_pct"].get<double>(), 80.0);
  EXPECT_THROW(scene_nbv_curves_from_json(nlohmann::json{{"scene", "x"}}, "bad.json"), Error);
}

TEST(NbvBenchmark, ConfigRefusesBadCheckpointsAndTsdf) {
  NbvBenchmarkConfig c;
  c.checkpoints = {4, 2};
  EXPECT_THROW(c.validate(), Error);
  c = NbvBenchmarkConfig{};
  c.checkpoints = {0, 2};
  EXPECT_THROW(c.validate(), Error);
  c = NbvBenchmarkConfig{};
  c.fusion.method = fusion::FusionMethod::Tsdf;
  EXPECT_THROW(c.validate(), Error);
}

SceneNbvCurves curves_of(const std::string& scene, double completeness) {
  SceneNbvCurves s;
  s.scene = scene;
  s.bin = "low";
  s.views = 42;
  CurvePoint p;
  p.views = 1;
  p.metrics.completeness_pct = completeness;
  s.curves.push_back({"dome", 0, {0}, {p}});
  s.all_views = p;
  return s;
}

TEST(NbvBenchmark, ARunResumesFromThePerSceneFilesOfItsWorkFolder) {
  // Two scene folders with no views at all: computing either would throw, so a run that succeeds
  // read both from the work folder.
  test::TempDir tmp;
  std::filesystem::create_directories(tmp / "data/Gear/Scene_2");
  std::filesystem::create_directories(tmp / "data/Gear/Scene_10");
  std::filesystem::create_directories(tmp / "work");
  io::write_json_file(tmp / "work/Gear_Scene_2.json", to_json(curves_of("Gear/Scene_2", 20.0)), 1);
  io::write_json_file(tmp / "work/Gear_Scene_10.json", to_json(curves_of("Gear/Scene_10", 70.0)), 1);
  std::vector<std::string> seen;
  const auto runs = run_nbv_benchmark(tmp / "data", "all", tmp / "work", NbvBenchmarkConfig{},
                                      [&](const NbvSceneRun& r) { seen.push_back(r.id); });
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(seen, (std::vector<std::string>{"Gear/Scene_2", "Gear/Scene_10"}));  // by number, not by name
  EXPECT_TRUE(runs[0].reused && runs[1].reused);
  EXPECT_EQ(runs[1].file, tmp / "work/Gear_Scene_10.json");
  EXPECT_DOUBLE_EQ(runs[0].curves.curves[0].points[0].metrics.completeness_pct, 20.0);
  EXPECT_DOUBLE_EQ(runs[1].curves.all_views.metrics.completeness_pct, 70.0);
  // A listed subset runs only those; a scene without a per-scene file is computed (and this one,
  // with no views, fails naming its folder); a per-scene file that does not parse is named.
  EXPECT_EQ(run_nbv_benchmark(tmp / "data", "Gear/Scene_10", tmp / "work", NbvBenchmarkConfig{}).size(), 1u);
  std::filesystem::remove(tmp / "work/Gear_Scene_2.json");
  EXPECT_THROW(run_nbv_benchmark(tmp / "data", "all", tmp / "work", NbvBenchmarkConfig{}), Error);
  io::write_json_file(tmp / "work/Gear_Scene_2.json", nlohmann::json{{"scene", "x"}}, 1);
  try {
    run_nbv_benchmark(tmp / "data", "Gear/Scene_2", tmp / "work", NbvBenchmarkConfig{});
    FAIL() << "a malformed per-scene file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Gear_Scene_2.json"), std::string::npos) << e.what();
  }
  NbvBenchmarkConfig bad;
  bad.checkpoints = {};
  EXPECT_THROW(run_nbv_benchmark(tmp / "data", "all", tmp / "work", bad), Error);
}

}  // namespace
}  // namespace binfuse::eval
