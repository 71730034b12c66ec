// eval/detection_inputs: the "stats" object of detect's JSON holds every PpfStats count and stage
// time under its own name (values set by hand, each one different), and nothing else.
#include "binfuse/eval/detection_inputs.h"

#include <gtest/gtest.h>

namespace binfuse::eval {
namespace {

TEST(DetectionInputs, StatsJsonNamesEveryCountAndStage) {
  pose::PpfStats s;
  s.input_points = 1, s.cropped_points = 2, s.scene_points = 3, s.reference_points = 4;
  s.pairs = 5, s.voted_poses = 6, s.clusters = 7, s.votes = 8, s.normals_estimated = 9;
  s.preprocess_s = 0.5, s.voting_s = 1.5, s.clustering_s = 2.5, s.icp_s = 3.5;
  const nlohmann::json j = stats_json(s);
  EXPECT_EQ(j.size(), 12u);
  EXPECT_EQ(j["input_points"], 1);
  EXPECT_EQ(j["cropped_points"], 2);
  EXPECT_EQ(j["scene_points"], 3);
  EXPECT_EQ(j["reference_points"], 4);
  EXPECT_EQ(j["pairs"], 5);
  EXPECT_EQ(j["voted_poses"], 6);
  EXPECT_EQ(j["clusters"], 7);
  EXPECT_FALSE(j.contains("votes"));
  EXPECT_EQ(j["normals_estimated"], 9);
  EXPECT_DOUBLE_EQ(j["preprocess_s"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["voting_s"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["clustering_s"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(j["icp_s"].get<double>(), 3.5);
}

}  // namespace
}  // namespace binfuse::eval
