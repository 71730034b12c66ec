// The detection protocol (SPEC §10.2) on constructed hypotheses and instances, with the expected
// matches worked out by hand.
#include "binfuse/eval/detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "binfuse/core/error.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/nbv/view_source.h"
#include "binfuse/io/json_util.h"
#include "test_support.h"
#include "two_point_model.h"

namespace binfuse::eval {
namespace {

// A model of diameter 20 (two points 20 mm apart): ADD of a pure translation is its length.
using test::at;
using test::kDiameter;
using test::metric;

const std::vector<GroundTruthInstance> kInstances = {
    {"Object_1", at(0), 0.9}, {"Object_2", at(100), 0.6}, {"Object_3", at(200), 0.3}};

TEST(Detection, TopKGreedyOneToOne) {
  // Scores 10, 9, 8: H1 (error 1.0 to Object_1), H2 (error 0.5 to Object_1), H3 (Object_2).
  const std::vector<ScoredPose> h = {{at(100.5), 8.0}, {at(1.0), 10.0}, {at(0.0, 0.5), 9.0}};
  // Threshold 0.5: k = 2 (Objects 1, 2); the top 2 are H1 and H2. H1 takes Object_1; H2's only
  // correct instance is taken -> unmatched. H3 is not among the top k. 1 of 2.
  SceneMatch m = match_detections(h, kInstances, metric(), pose::PoseErrorKind::add, kDiameter);
  EXPECT_EQ(m.counted, 2);
  EXPECT_EQ(m.matched, 1);
  ASSERT_EQ(m.matched_instance.size(), 2u);
  EXPECT_EQ(m.matched_instance[0], 0);
  EXPECT_EQ(m.matched_instance[1], -1);
  EXPECT_NEAR(m.best_error_mm[1], 0.5, 1e-12);
  // Threshold 0.1: k = 3, all three hypotheses ranked; H3 matches Object_2. 2 of 3.
  DetectionProtocolConfig low;
  low.visibility_threshold = 0.1;
  m = match_detections(h, kInstances, metric(), pose::PoseErrorKind::add, kDiameter, low);
  EXPECT_EQ(m.counted, 3);
  EXPECT_EQ(m.matched, 2);
  EXPECT_EQ(m.matched_instance[2], 1);
}

TEST(Detection, AHypothesisTakesTheClosestFreeInstance) {
  // Two instances 3 mm apart and a hypothesis 1 mm from B, 2 mm from A; with the limit at
  // 0.25 d = 5 mm both are correct and it must take B, the closer. The next one takes A.
  const std::vector<GroundTruthInstance> inst = {{"A", at(0), 1.0}, {"B", at(3), 1.0}};
  const std::vector<ScoredPose> h = {{at(2), 5.0}, {at(0.2), 4.0}};
  DetectionProtocolConfig c;
  c.correct_ratio = 0.25;
  const SceneMatch m = match_detections(h, inst, metric(), pose::PoseErrorKind::add, kDiameter, c);
  EXPECT_EQ(m.matched, 2);
  EXPECT_EQ(m.matched_instance[0], 1);  // B
  EXPECT_EQ(m.matched_instance[1], 0);  // A, still free
}

TEST(Detection, ErrorAtTheLimitIsNotCorrect) {
  const std::vector<GroundTruthInstance> inst = {{"A", at(0), 1.0}};
  const std::vector<ScoredPose> h = {{at(2.0), 1.0}};  // exactly 0.1 d
  EXPECT_EQ(match_detections(h, inst, metric(), pose::PoseErrorKind::add, kDiameter).matched, 0);
  const std::vector<ScoredPose> none;
  const SceneMatch m = match_detections(none, inst, metric(), pose::PoseErrorKind::add, kDiameter);
  EXPECT_EQ(m.counted, 1);
  EXPECT_EQ(m.matched, 0);
}

TEST(Detection, TallySumsOverScenesBeforeDividing) {
  DetectionTally t;
  SceneMatch a, b;
  a.counted = 1, a.matched = 1;   // 100 %
  b.counted = 9, b.matched = 0;   // 0 %
  t.add(a);
  t.add(b);
  EXPECT_NEAR(t.rate_percent(), 10.0, 1e-12);  // not the mean of 100 and 0
  EXPECT_TRUE(std::isnan(DetectionTally{}.rate_percent()));
}

TEST(Detection, ReadsSimulatorGroundTruth) {
  test::TempDir tmp;
  const auto scene_dir = tmp / "Gear" / "Scene_1";
  std::filesystem::create_directories(scene_dir / "Sim");
  io::write_json_file(scene_dir / "Sim" / "scene.json",
                      {{"top_centre_view", "view_2"}, {"part", {{"symmetry", "discrete"}}}});
  io::write_json_file(scene_dir / "Sim" / "visibility.json",
                      {{"view_2", {{"Object_1", {{"visib_fract", 0.75}}}, {"Object_2", {{"visib_fract", 0.05}}}}}});
  io::RobiScene scene;
  scene.scene_dir = scene_dir;
  scene.objects = {{"Object_1", at(1)}, {"Object_2", at(2)}};
  for (const char* v : {"view_0", "view_1", "view_2"}) {
    io::RobiView view;
    view.name = v;
    scene.views.push_back(view);
  }
  EXPECT_EQ(top_centre_view(scene_dir), "view_2");
  EXPECT_EQ(top_centre_view_index(scene), 2u);
  const auto inst = read_ground_truth_instances(scene, "view_2");
  ASSERT_EQ(inst.size(), 2u);
  EXPECT_EQ(inst[0].name, "Object_1");
  EXPECT_DOUBLE_EQ(inst[0].visib_fract, 0.75);
  EXPECT_DOUBLE_EQ(inst[1].T_world_object.translation().x(), 2.0);
  EXPECT_EQ(error_kind_of(scene), pose::PoseErrorKind::add_s);
  EXPECT_THROW(read_ground_truth_instances(scene, "view_9"), Error);
  EXPECT_THROW(top_centre_view(tmp.path()), Error);
}

// Fuzz finding (sim_scene_json, 2026-12-24): an entry of Sim/scene.json or Sim/visibility.json with
// the wrong type escaped as nlohmann's type_error (the fuzzer's process aborted); it is a
// binfuse::Error naming the file and the entry.
TEST(Detection, WrongTypedSimulatorEntriesAreErrorsNamingTheFileAndEntry) {
  test::TempDir tmp;
  const auto scene_dir = tmp / "Gear" / "Scene_1";
  std::filesystem::create_directories(scene_dir / "Sim");
  io::RobiScene scene;
  scene.scene_dir = scene_dir;
  scene.objects = {{"Object_1", at(1)}};
  io::RobiView view;
  view.name = "view_0";
  scene.views.push_back(view);
  const std::string file = (scene_dir / "Sim" / "scene.json").string();
  const auto expect_error = [&](const std::function<void()>& read, const std::string& says) {
    try {
      read();
      ADD_FAILURE() << "no error; expected one saying " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  io::write_json_file(scene_dir / "Sim" / "scene.json",
                      {{"bin", 3}, {"part", {{"category", true}, {"symmetry", {1, 2}}}}, {"bin_inner_mm", {1, 2}}});
  expect_error([&] { (void)category_of(scene); }, "'part.category' must be a string, not boolean");
  expect_error([&] { (void)bin_of(scene); }, "'bin' must be a string, not number");
  expect_error([&] { (void)error_kind_of(scene); }, "'part.symmetry' must be a string, not array");
  expect_error([&] { (void)category_of(scene); }, file);
  expect_error([&] { (void)nbv::simulated_bin_box(scene, 40.0); }, "'bin_inner_mm' must be 3 finite numbers");
  // A "part" that is there but no object is an error too, for either entry read below it.
  io::write_json_file(scene_dir / "Sim" / "scene.json", {{"part", 7}, {"top_centre_view", "view_0"}});
  expect_error([&] { (void)category_of(scene); }, "'part' must be an object, not number");
  expect_error([&] { (void)error_kind_of(scene); }, "'part' must be an object, not number");
  // Absent entries keep their defaults.
  io::write_json_file(scene_dir / "Sim" / "scene.json", {{"top_centre_view", "view_0"}});
  EXPECT_EQ(bin_of(scene), "unknown");
  EXPECT_EQ(category_of(scene), "other");
  EXPECT_EQ(error_kind_of(scene), pose::PoseErrorKind::add);
  io::write_json_file(scene_dir / "Sim" / "visibility.json", {{"view_0", {{"Object_1", {{"visib_fract", "most"}}}}}});
  expect_error([&] { (void)read_ground_truth_instances(scene, "view_0"); }, "visib_fract of Object_1 in view view_0 is not a number");
  // A visible fraction outside [0, 1] is no fraction (1.5 would count a part as more than visible).
  for (const double bad : {-0.25, 1.5}) {
    io::write_json_file(scene_dir / "Sim" / "visibility.json", {{"view_0", {{"Object_1", {{"visib_fract", bad}}}}}});
    expect_error([&] { (void)read_ground_truth_instances(scene, "view_0"); }, "not a fraction in [0, 1]");
  }
  io::write_json_file(scene_dir / "Sim" / "visibility.json", {{"view_0", {{"Object_1", {{"visib_fract", -1e-9}}}}}});
  expect_error([&] { (void)read_ground_truth_instances(scene, "view_0"); }, "is -1e-09, not a fraction");
  io::write_json_file(scene_dir / "Sim" / "visibility.json", {{"view_0", {{"Object_1", {{"visib_fract", 1.0}}}}}});
  EXPECT_DOUBLE_EQ(read_ground_truth_instances(scene, "view_0").at(0).visib_fract, 1.0);
}

}  // namespace
}  // namespace binfuse::eval
