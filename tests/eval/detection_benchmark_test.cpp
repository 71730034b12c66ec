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
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id(), "DIN/Scene_1");
  EXPECT_THROW(detection_scenes(dir / "data", {}, "Gear/3"), Error);
  EXPECT_THROW(detection_scenes(dir / "data", {}, "test"), Error);  // no fused folder
  EXPECT_THROW(detection_scenes(dir / "nowhere", {}, "all"), Error);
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
}

}  // namespace
}  // namespace binfuse::eval
