// The view orders of bench-nbv against hand-worked examples, its per-scene JSON round trip (with the
// detection counts, and a file written before detection was measured), the pooling of detection
// counts per bin by hand, and the resume of a run from the per-scene files of its work folder.
#include "binfuse/eval/nbv_benchmark.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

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

CurvePoint detected(size_t views, int matched, int instances) {
  CurvePoint p;
  p.views = views;
  p.metrics.completeness_pct = 50.0;
  p.detection = PointDetection{matched, instances, 0.25, ""};
  return p;
}

TEST(NbvBenchmark, DetectionCountsRoundTripAndAFileWithoutThemReadsAsNotMeasured) {
  SceneNbvCurves s;
  s.scene = "Gear/Scene_2";
  s.bin = "full";
  s.views = 88;
  CurvePoint failed = detected(2, 0, 6);
  failed.detection->failure = "no scene point lies inside the crop box";
  CurvePoint unmeasured;
  unmeasured.views = 4;
  s.curves.push_back({"dome", 0, {0, 1, 2, 3}, {detected(1, 3, 6), failed, unmeasured}});
  s.all_views = detected(88, 5, 6);
  const nlohmann::json j = to_json(s);
  EXPECT_DOUBLE_EQ(j["curves"][0]["points"][0]["detection_pct"].get<double>(), 50.0);  // 3 / 6
  EXPECT_TRUE(j["curves"][0]["points"][2]["detection_pct"].is_null());
  const SceneNbvCurves back = scene_nbv_curves_from_json(j, "test");
  const auto& pts = back.curves.at(0).points;
  ASSERT_EQ(pts.size(), 3u);
  ASSERT_TRUE(pts[0].detection && pts[1].detection && back.all_views.detection);
  EXPECT_EQ(pts[0].detection->matched, 3);
  EXPECT_EQ(pts[0].detection->instances, 6);
  EXPECT_DOUBLE_EQ(pts[0].detection->seconds, 0.25);
  EXPECT_EQ(pts[1].detection->failure, "no scene point lies inside the crop box");
  EXPECT_TRUE(pts[0].detection->failure.empty());
  EXPECT_FALSE(pts[2].detection);
  EXPECT_EQ(back.all_views.detection->matched, 5);

  // A per-scene file as bench-nbv wrote it before detection was measured (detection_pct null,
  // no counts): it loads, with detection not measured, and pools to null.
  const nlohmann::json old = nlohmann::json::parse(R"({"scene": "Gear/Scene_2", "bin": "full", "views": 88,
      "seconds": 318.9, "all_views": {"views": 88, "completeness_pct": 93.1, "mean_distance_mm": 0.82,
      "outlier_pct": 6.1, "detection_pct": null, "vertices": 3495729, "truth_samples": 641567,
      "truth_samples_reached": 597304},
      "curves": [{"strategy": "dome", "seed": 0, "order": [0, 1], "points": [{"views": 1,
      "completeness_pct": 37.5, "mean_distance_mm": 0.67, "outlier_pct": 0.5, "detection_pct": null,
      "vertices": 592064, "truth_samples": 641567, "truth_samples_reached": 240895}]}]})");
  const SceneNbvCurves o = scene_nbv_curves_from_json(old, "old.json");
  ASSERT_EQ(o.curves.size(), 1u);
  EXPECT_FALSE(o.curves[0].points.at(0).detection);
  EXPECT_FALSE(o.all_views.detection);
  EXPECT_DOUBLE_EQ(o.curves[0].points[0].metrics.completeness_pct, 37.5);
  const nlohmann::json pooled = nbv_results_json({o}, NbvBenchmarkConfig{});
  EXPECT_TRUE(pooled["curves"]["dome"]["full"][0]["detection_pct"].is_null());
  EXPECT_FALSE(pooled["curves"]["dome"]["full"][0].contains("detection_matched"));
  EXPECT_TRUE(pooled["all_views"]["full"]["detection_pct"].is_null());
  // The settings say so, though the config has detection on (the files predate it).
  EXPECT_FALSE(pooled["settings"]["detection"]["measured"].get<bool>());
  // Written back, it is still without detection.
  EXPECT_FALSE(scene_nbv_curves_from_json(to_json(o), "again").curves[0].points[0].detection);
  // Counts without their seconds are malformed.
  nlohmann::json broken = j;
  broken["curves"][0]["points"][0].erase("detection_seconds");
  EXPECT_THROW(scene_nbv_curves_from_json(broken, "broken.json"), Error);
}

TEST(NbvBenchmark, DetectionIsPooledAsMatchedOverInstancesSummedOverTheScenesOfABin) {
  // Full bins A (10 instances) and B (5), low bin C (5). At 2 views: nbv A 3, B 4, C 1 matched;
  // random seed 1: A 2, B 3; seed 2: A 5, B 1 (C has no random curve). At 1 view B was not
  // measured. All views: A 6, B 5, C not measured.
  auto scene = [](const std::string& id, const std::string& bin) {
    SceneNbvCurves s;
    s.scene = id;
    s.bin = bin;
    s.views = 30;
    return s;
  };
  SceneNbvCurves a = scene("Gear/Scene_2", "full"), b = scene("Gear/Scene_3", "full"), c = scene("Gear/Scene_5", "low");
  CurvePoint b1;
  b1.views = 1;
  a.curves = {{"nbv", 0, {0, 4}, {detected(1, 1, 10), detected(2, 3, 10)}},
              {"random", 1, {0, 7}, {detected(1, 1, 10), detected(2, 2, 10)}},
              {"random", 2, {0, 9}, {detected(1, 1, 10), detected(2, 5, 10)}}};
  b.curves = {{"nbv", 0, {0, 4}, {b1, detected(2, 4, 5)}},
              {"random", 1, {0, 7}, {b1, detected(2, 3, 5)}},
              {"random", 2, {0, 9}, {b1, detected(2, 1, 5)}}};
  c.curves = {{"nbv", 0, {0, 4}, {detected(1, 0, 5), detected(2, 1, 5)}}};
  a.all_views = detected(30, 6, 10);
  b.all_views = detected(30, 5, 5);
  c.all_views.views = 30;
  const nlohmann::json j = nbv_results_json({a, b, c}, NbvBenchmarkConfig{});
  const auto& nbv = j["curves"]["nbv"];
  EXPECT_NEAR(nbv["full"][1]["detection_pct"].get<double>(), 100.0 * 7 / 15, 1e-12);  // not (30 + 80) / 2
  EXPECT_EQ(nbv["full"][1]["detection_matched"].get<long>(), 7);
  EXPECT_EQ(nbv["full"][1]["detection_instances"].get<long>(), 15);
  EXPECT_NEAR(nbv["low"][1]["detection_pct"].get<double>(), 20.0, 1e-12);
  EXPECT_NEAR(nbv["total"][1]["detection_pct"].get<double>(), 40.0, 1e-12);  // 8 / 20
  // One view: B not measured, so full and total are null; low (C alone) is 0 of 5.
  EXPECT_TRUE(nbv["full"][0]["detection_pct"].is_null());
  EXPECT_TRUE(nbv["total"][0]["detection_pct"].is_null());
  EXPECT_FALSE(nbv["total"][0].contains("detection_matched"));
  EXPECT_DOUBLE_EQ(nbv["low"][0]["detection_pct"].get<double>(), 0.0);
  // Random: seed 1 5 / 15, seed 2 6 / 15; the mean 36.67 %, the spread |40 - 33.33| / sqrt 2.
  const auto& r = j["curves"]["random"]["full"][1];
  EXPECT_NEAR(r["detection_pct"].get<double>(), 100.0 * 11 / 30, 1e-12);
  EXPECT_NEAR(r["detection_pct_sd"].get<double>(), (100.0 / 15) / std::sqrt(2.0), 1e-12);
  // Its counts are per seed (means over the seeds), not the sums over seeds: 5.5 of 15.
  EXPECT_DOUBLE_EQ(r["detection_matched"].get<double>(), 5.5);
  EXPECT_DOUBLE_EQ(r["detection_instances"].get<double>(), 15.0);
  EXPECT_FALSE(j["curves"]["random"]["full"][0].contains("detection_matched"));  // B not measured at 1 view
  EXPECT_TRUE(j["curves"]["random"]["full"][0]["detection_pct"].is_null());
  EXPECT_TRUE(j["curves"]["random"]["full"][0]["detection_pct_sd"].is_null());
  // All views: full 11 / 15; low and total lack C.
  EXPECT_NEAR(j["all_views"]["full"]["detection_pct"].get<double>(), 100.0 * 11 / 15, 1e-12);
  EXPECT_TRUE(j["all_views"]["low"]["detection_pct"].is_null());
  EXPECT_TRUE(j["all_views"]["total"]["detection_pct"].is_null());
  // The per-scene rows keep the counts; the settings say how it was measured.
  EXPECT_EQ(j["scenes"][1]["curves"][0]["points"][1]["detection_matched"].get<int>(), 4);
  EXPECT_TRUE(j["settings"]["detection"]["measured"].get<bool>());
  EXPECT_DOUBLE_EQ(j["settings"]["detection"]["mean_seconds"].get<double>(), 0.25);
  // No instance counted: no rate.
  SceneNbvCurves empty = scene("Gear/Scene_7", "full");
  empty.curves = {{"dome", 0, {0}, {detected(1, 0, 0)}}};
  EXPECT_TRUE(nbv_results_json({empty}, NbvBenchmarkConfig{})["curves"]["dome"]["full"][0]["detection_pct"].is_null());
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
  // The detector's settings, named as the detector's fields.
  for (const auto& [set, field] :
       std::vector<std::pair<std::function<void(NbvBenchmarkConfig&)>, std::string>>{
           {[](NbvBenchmarkConfig& x) { x.detector.floor_margin_mm = -1.0; }, "detector.floor_margin_mm"},
           {[](NbvBenchmarkConfig& x) { x.detector.ppf.reference_point_step = 0; },
            "detector.ppf.reference_point_step"}}) {
    c = NbvBenchmarkConfig{};
    EXPECT_NO_THROW(c.validate());
    set(c);
    try {
      c.validate();
      ADD_FAILURE() << field << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), field);
    }
  }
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
  EXPECT_FALSE(runs[0].curves.all_views.detection);  // reused as it is: not measured, not recomputed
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
