// The Table 2 bookkeeping of eval/detection_benchmark: scene lists and the tally of hand-made
// per-scene matches (rates computed by hand). The detection itself: CliBenchDetect.
#include "binfuse/eval/detection_benchmark.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

TEST(DetectionBenchmark, ScenesFromFoldersAndLists) {
  test::TempDir dir;
  for (const char* s : {"data/Gear/Scene_3", "data/Gear/Scene_10", "data/DIN/Scene_1", "data/Gear/notes",
                        "fused/Gear/Scene_3"})
    std::filesystem::create_directories(dir / s);
  const auto all = detection_scenes(dir / "data", {}, "all");
  ASSERT_EQ(all.size(), 3u);  // "notes" is not a scene
  EXPECT_EQ(all[0].id(), "DIN/Scene_1");
  EXPECT_EQ(all[1].id(), "Gear/Scene_3");
  EXPECT_EQ(all[2].id(), "Gear/Scene_10");
  const auto test = detection_scenes(dir / "data", dir / "fused", "test");
  ASSERT_EQ(test.size(), 1u);
  EXPECT_EQ(test[0].id(), "Gear/Scene_3");
  const auto listed = detection_scenes(dir / "data", {}, "Gear/Scene_10,DIN/Scene_1");
  ASSERT_EQ(listed.size(), 2u);  // a list keeps its order
  EXPECT_EQ(listed[0].id(), "Gear/Scene_10");
  EXPECT_EQ(listed[1].id(), "DIN/Scene_1");
  try {
    detection_scenes(dir / "data", {}, "Gear/Scene_3,DIN/Scene_1,Gear/Scene_3");
    ADD_FAILURE() << "Gear/Scene_3 twice was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scenes");
    EXPECT_EQ(e.problem(), "the scene 'Gear/Scene_3' is listed twice");
  }
  EXPECT_THROW(detection_scenes(dir / "data", {}, "Gear/3"), Error);
  EXPECT_THROW(detection_scenes(dir / "data", {}, "test"), Error);  // no fused folder
  EXPECT_THROW(detection_scenes(dir / "nowhere", {}, "all"), Error);
  // F4: a listed scene that does not exist is an error naming it, not a scene skipped with a note.
  try {
    detection_scenes(dir / "data", {}, "Gear/Scene_3,Gear/Scene_9");
    ADD_FAILURE() << "Gear/Scene_9 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scenes");
    EXPECT_NE(e.problem().find("'Gear/Scene_9' does not exist"), std::string::npos) << e.what();
  }
}

SceneDetection scene(const std::string& part, int number, const std::string& bin, int matched_psdf, int k) {
  SceneDetection s;
  s.scene = {part, number};
  s.bin = bin;
  s.k_05 = k;
  DetectionRun r;
  r.input = "psdf";
  r.visib_05.counted = k;
  r.visib_05.matched = matched_psdf;
  r.visib_01 = r.visib_05;
  r.seconds = 2.0 * number;
  s.runs.push_back(r);
  return s;
}

TEST(DetectionBenchmark, TableSumsMatchesBeforeDividing) {
  // Gear full 3 / 10 and low 4 / 5, DIN full 1 / 5: Gear total 7 / 15, full total 4 / 15, total 8 / 20.
  SceneDetection skipped;
  skipped.scene = {"Gear", 9};
  skipped.notes.push_back("Gear/Scene_9: skipped");
  DetectionBenchmarkConfig c;
  const nlohmann::json t = make_table2({scene("Gear", 1, "full", 3, 10), scene("Gear", 4, "low", 4, 5),
                                        scene("DIN", 1, "full", 1, 5), skipped},
                                       c, {"extra"});
  EXPECT_DOUBLE_EQ(t["table2"]["full"]["Gear"]["psdf"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(t["table2"]["total"]["Gear"]["psdf"].get<double>(), 100.0 * 7 / 15);
  EXPECT_DOUBLE_EQ(t["table2"]["full"]["total"]["psdf"].get<double>(), 100.0 * 4 / 15);
  EXPECT_DOUBLE_EQ(t["table2"]["total"]["total"]["psdf"].get<double>(), 40.0);
  EXPECT_EQ(t["counts"]["total"]["total"]["psdf"]["instances"].get<long>(), 20);
  EXPECT_DOUBLE_EQ(t["mean_detect_seconds"]["psdf"].get<double>(), (2.0 + 8.0 + 2.0) / 3);
  EXPECT_EQ(t["scenes"].size(), 3u);
  EXPECT_EQ(t["notes"].size(), 2u);
  EXPECT_FALSE(t["table2"]["total"]["total"].contains("tsdf"));
}

TEST(DetectionBenchmark, ConfigRefusesUnknownInputsAndNegativeMargins) {
  DetectionBenchmarkConfig c;
  EXPECT_NO_THROW(c.validate());
  c.inputs = {"psdf", "voxblox"};
  EXPECT_THROW(c.validate(), Error);
  c = DetectionBenchmarkConfig{};
  c.floor_margin_mm = -1.0;
  EXPECT_THROW(c.validate(), Error);
  // F4: the detector's settings are checked with the benchmark's, before anything is loaded.
  c = DetectionBenchmarkConfig{};
  c.ppf.reference_point_step = 0;
  try {
    c.validate();
    ADD_FAILURE() << "reference_point_step 0 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "ppf.reference_point_step");
  }
}

// F4: a run whose detector failed still counts as no detection, but the table marks it.
TEST(DetectionBenchmark, FailedRunsAreMarkedInTheTable) {
  SceneDetection ok = scene("Gear", 1, "full", 3, 10), failed = scene("Gear", 2, "full", 0, 10);
  failed.runs[0].failure = "no scene point lies inside the crop box";
  const nlohmann::json t = make_table2({ok, failed}, DetectionBenchmarkConfig{}, {});
  EXPECT_DOUBLE_EQ(t["table2"]["full"]["Gear"]["psdf"].get<double>(), 15.0);  // 3 of 20
  EXPECT_EQ(t["failed_runs"]["full"]["Gear"]["psdf"].get<int>(), 1);
  EXPECT_EQ(t["failed_runs"]["total"]["total"]["psdf"].get<int>(), 1);
  EXPECT_FALSE(t["scenes"][0]["psdf"].contains("failure"));
  EXPECT_EQ(t["scenes"][1]["psdf"]["failure"], "no scene point lies inside the crop box");
  EXPECT_TRUE(make_table2({ok}, DetectionBenchmarkConfig{}, {})["failed_runs"].empty());
}

// F4: the runs are counted across scenes (a skipped scene has none); the first failure is named, and
// a benchmark in which no run took place or every run failed is refused instead of a 0 % table.
TEST(DetectionBenchmark, RunsAreCountedAndAnEmptyOrAllFailedBenchmarkIsRefused) {
  SceneDetection ok = scene("Gear", 1, "full", 3, 10), failed = scene("Gear", 2, "full", 0, 10), skipped;
  skipped.scene = {"Gear", 9};
  failed.runs[0].failure = "no scene point lies inside the crop box";
  DetectionRun second = failed.runs[0];
  second.input = "tsdf";
  second.failure = "another failure";
  failed.runs.push_back(second);
  ok.runs.push_back(ok.runs[0]);
  ok.runs[1].input = "tsdf";
  // 2 + 2 + 0 runs; 2 failed, both in Gear/Scene_2, the psdf run first.
  const DetectionRunCount count = count_runs({ok, failed, skipped});
  EXPECT_EQ(count.runs, 4u);
  EXPECT_EQ(count.failed, 2u);
  EXPECT_EQ(count.first_failure, "Gear/Scene_2 psdf: no scene point lies inside the crop box");
  EXPECT_NO_THROW(check_table2_runs(count, "all"));
  EXPECT_TRUE(count_runs({ok}).first_failure.empty());
  EXPECT_EQ(count_runs({ok}).failed, 0u);

  const DetectionRunCount none = count_runs({skipped});
  EXPECT_EQ(none.runs, 0u);
  try {
    check_table2_runs(none, "Gear/Scene_9");
    ADD_FAILURE() << "a benchmark without runs was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scenes");
    EXPECT_NE(e.problem().find("no detection ran in 'Gear/Scene_9'"), std::string::npos) << e.what();
  }
  const DetectionRunCount all_failed = count_runs({failed});
  EXPECT_EQ(all_failed.runs, 2u);
  EXPECT_EQ(all_failed.failed, 2u);
  try {
    check_table2_runs(all_failed, "Gear/Scene_2");
    ADD_FAILURE() << "a benchmark whose runs all failed was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "table2");
    EXPECT_NE(e.problem().find("every detection run failed (2 of 2)"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("the first: Gear/Scene_2 psdf: no scene point"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace binfuse::eval

namespace binfuse::eval {
namespace {

// run_detection_benchmark: the scenes in order, each reported once; scenes without Sim/ are skipped
// with a note, so a data set of such scenes has no run and is refused (naming the scene list),
// and the settings are checked before the data set is looked at.
TEST(DetectionBenchmark, RunVisitsTheScenesInOrderAndRefusesABenchmarkWithoutRuns) {
  test::TempDir dir;
  for (const char* s : {"data/Gear/Scene_10", "data/Gear/Scene_2", "data/DIN/Scene_1"})
    std::filesystem::create_directories(dir / s);
  std::vector<std::string> visited, notes;
  try {
    run_detection_benchmark(dir / "data", "all", DetectionBenchmarkConfig{}, [&](const SceneDetection& s) {
      visited.push_back(s.scene.id());
      EXPECT_TRUE(s.runs.empty());
      EXPECT_TRUE(s.bin.empty());
      notes.insert(notes.end(), s.notes.begin(), s.notes.end());
    });
    ADD_FAILURE() << "a benchmark without runs was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scenes");
    EXPECT_NE(e.problem().find("no detection ran in 'all'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(visited, (std::vector<std::string>{"DIN/Scene_1", "Gear/Scene_2", "Gear/Scene_10"}));
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0].rfind("DIN/Scene_1: skipped, no Sim/", 0), 0u) << notes[0];

  // A bad setting is named before the (missing) data set is.
  DetectionBenchmarkConfig bad;
  bad.inputs = {"voxblox"};
  bool called = false;
  try {
    run_detection_benchmark(dir / "nowhere", "all", bad, [&](const SceneDetection&) { called = true; });
    ADD_FAILURE() << "an unknown input was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("unknown detection input 'voxblox'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(called);
  // A listed scene that is missing stops the run before any scene is visited.
  EXPECT_THROW(run_detection_benchmark(dir / "data", "Gear/Scene_2,Gear/Scene_9", DetectionBenchmarkConfig{},
                                       [&](const SceneDetection&) { called = true; }),
               Error);
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace binfuse::eval
