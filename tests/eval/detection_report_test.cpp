// eval/detection_report: the labels of detect's hypotheses and the JSON built from the typed report,
// on constructed hypotheses and instances whose matches are worked out by hand (a model of two points
// 20 mm apart: the ADD of a pure translation is its length; correct below 0.1 d = 2 mm).
#include "binfuse/eval/detection_report.h"

#include <gtest/gtest.h>

#include "binfuse/io/json_util.h"
#include "two_point_model.h"

namespace binfuse::eval {
namespace {

// A model of diameter 20 (two points 20 mm apart): ADD of a pure translation is its length.
using test::at;
using test::kDiameter;
using test::metric;

DetectionTruth truth() {
  DetectionTruth t;
  t.source = "data/Part/Scene_1";
  t.view = "view_1";
  t.instances = {{"Object_1", at(0), 0.9}, {"Object_2", at(100), 0.2}, {"Object_3", at(300), 0.1}};
  t.visibility_known = true;
  return t;
}

pose::PoseHypothesis hypothesis(const Pose& T, double score) {
  pose::PoseHypothesis h;
  h.T_scene_model = h.T_unrefined = T;
  h.score = score;
  return h;
}

// Scores 9, 5, 1: H0 at 100.5 takes Object_2 (0.5 mm); H1 at 100.2 finds Object_2 taken and Object_1
// 99.8 mm away: wrong, its error the nearest instance's, 0.2 mm; H2 at (0, 0.3) takes Object_1 (0.3 mm).
// Object_3 (300 mm away from all) stays free.
const std::vector<pose::PoseHypothesis> kHypotheses = {hypothesis(at(100.5), 9.0), hypothesis(at(100.2), 5.0),
                                                       hypothesis(at(0.0, 0.3), 1.0)};

std::vector<ScoredPose> scored(const std::vector<pose::PoseHypothesis>& h) {
  std::vector<ScoredPose> s;
  for (const auto& x : h) s.push_back({x.T_scene_model, x.score});
  return s;
}

TEST(DetectionReport, LabelsAreGreedyOneToOneInScoreOrder) {
  const auto labels = label_hypotheses(scored(kHypotheses), truth(), metric(), kDiameter);
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_TRUE(labels[0].correct);
  EXPECT_EQ(labels[0].gt_instance, std::optional<size_t>(1));
  EXPECT_NEAR(labels[0].error_mm, 0.5, 1e-9);
  EXPECT_FALSE(labels[1].correct);
  EXPECT_FALSE(labels[1].gt_instance);
  EXPECT_NEAR(labels[1].error_mm, 0.2, 1e-9);
  EXPECT_TRUE(labels[2].correct);
  EXPECT_EQ(labels[2].gt_instance, std::optional<size_t>(0));
  EXPECT_NEAR(labels[2].error_mm, 0.3, 1e-9);
  // Labels follow the hypotheses' own order, whatever order their scores are in.
  const std::vector<pose::PoseHypothesis> shuffled = {kHypotheses[2], kHypotheses[0], kHypotheses[1]};
  const auto l2 = label_hypotheses(scored(shuffled), truth(), metric(), kDiameter);
  EXPECT_EQ(l2[0].gt_instance, std::optional<size_t>(0));
  EXPECT_EQ(l2[1].gt_instance, std::optional<size_t>(1));
  EXPECT_FALSE(l2[2].correct);
}

TEST(DetectionReport, CountsTheCorrectAndWritesDetectsJson) {
  DetectionReport r;
  r.model = "gear.stl";
  r.scene = "data/Part/Scene_1";
  r.input = "view_1 raw depth";
  r.diameter_mm = kDiameter;
  r.T_world_camera = at(0, 600);
  r.hypotheses = kHypotheses;
  EXPECT_EQ(r.correct_count(), 0u);  // no truth: nothing labelled
  nlohmann::json j = r.to_json();
  EXPECT_EQ(j["model"], "gear.stl");
  EXPECT_EQ(j["hypotheses"].size(), 3u);
  EXPECT_FALSE(j.contains("truth"));
  EXPECT_FALSE(j["hypotheses"][0].contains("correct"));
  // T_camera_object = T_world_camera^-1 T_world_object: (100.5, 0) - (0, 600).
  const Pose Tc = io::pose_from_json(j["hypotheses"][0]["T_camera_object"], "h");
  EXPECT_NEAR((Tc.translation() - Eigen::Vector3d(100.5, -600, 0)).norm(), 0.0, 1e-9);

  r.truth = truth();
  r.labels = label_hypotheses(scored(r.hypotheses), *r.truth, metric(), kDiameter);
  EXPECT_EQ(r.correct_count(), 2u);
  j = r.to_json();
  EXPECT_EQ(j["truth"], "data/Part/Scene_1");
  EXPECT_EQ(j["error_metric"], "ADD");
  EXPECT_DOUBLE_EQ(j["correct_below_mm"].get<double>(), 2.0);
  EXPECT_EQ(j["instances"]["total"], 3);
  EXPECT_EQ(j["instances"]["visible"], 1);  // visib_fract 0.9 >= 0.5; 0.2 and 0.1 not
  EXPECT_EQ(j["truth_poses"].size(), 3u);
  EXPECT_EQ(j["hypotheses"][0]["correct"], true);
  EXPECT_EQ(j["hypotheses"][0]["gt_instance"], 1);
  EXPECT_TRUE(j["hypotheses"][1]["gt_instance"].is_null());
  EXPECT_NEAR(j["hypotheses"][2]["error_mm"].get<double>(), 0.3, 1e-9);

  // The same labels as the JSON-side add_truth_labels that bench-detect uses.
  nlohmann::json k = {{"hypotheses", hypotheses_json(r.hypotheses, r.T_world_camera)}};
  add_truth_labels(k, *r.truth, metric(), kDiameter);
  EXPECT_EQ(k["hypotheses"], j["hypotheses"]);
  EXPECT_EQ(k["truth_poses"], j["truth_poses"]);
}

}  // namespace
}  // namespace binfuse::eval
