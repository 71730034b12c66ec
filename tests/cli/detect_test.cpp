// End to end: binfuse detect on PLY clouds written here (an asymmetric part of three boxes at a
// known pose on a floor), its labels against ground truth written here as a ROBI scene folder
// (--truth: the true pose is correct, a truth moved by 0.2 d is not), and its answers to bad input
// (empty scene, K = 0, a model in metres, a scene far smaller than the model): "error: ..." with
// exit status 2, or a warning.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"
#include "binfuse/io/robi.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using test::run_binfuse;

// A closed box mesh (outward winding) of the given size centred at c, appended to m.
void add_box(Mesh& m, const Eigen::Vector3f& size, const Eigen::Vector3f& c) {
  const auto base = static_cast<uint32_t>(m.vertices.size());
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(c + Eigen::Vector3f((i & 1 ? 0.5f : -0.5f) * size.x(), (i & 2 ? 0.5f : -0.5f) * size.y(),
                                             (i & 4 ? 0.5f : -0.5f) * size.z()));
  const uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

Mesh test_part(float scale = 1.0f) {
  Mesh m;
  add_box(m, {50, 30, 8}, {0, 0, 4});
  add_box(m, {8, 30, 25}, {21, 0, 20.5f});
  add_box(m, {14, 10, 10}, {-12, 7, 13});
  for (auto& v : m.vertices) v *= scale;
  return m;
}

Pose truth() {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.2, -0.4, 1).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(12, -7, 30);
  return p;
}

// The part's camera-facing surface (camera above at z = 500) at truth() plus a floor, 0.8 mm grid.
PointCloud test_scene() {
  const Mesh m = test_part();
  PointCloud c;
  const Pose T = truth();
  const Eigen::Vector3d cam(0, 0, 500);
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d a = T * m.vertices[t[0]].cast<double>(), b = T * m.vertices[t[1]].cast<double>(),
                          d = T * m.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(d - a);
    if (n.dot(cam - a) <= 0.0) continue;
    const int steps = static_cast<int>(std::max((b - a).norm(), (d - a).norm()) / 0.8) + 1;
    for (int i = 0; i <= steps; ++i)
      for (int j = 0; i + j <= steps; ++j)
        c.points.push_back((a + (b - a) * i / steps + (d - a) * j / steps).cast<float>());
  }
  for (float x = -45; x <= 45; x += 0.8f)
    for (float y = -45; y <= 45; y += 0.8f) c.points.emplace_back(x, y, 0.0f);
  return c;
}

// The part's diameter d as the detector defines it: the largest distance between two vertices.
double test_part_diameter() {
  const Mesh m = test_part();
  double d = 0.0;
  for (const auto& a : m.vertices)
    for (const auto& b : m.vertices) d = std::max(d, static_cast<double>((a - b).norm()));
  return d;
}

// A ROBI scene folder <root>/Part/Scene_1 with one empty view (a camera at z = 500 looking down)
// and the given instances in GT_world2obj.json: ground truth for --truth, no Sim/ extras.
std::filesystem::path write_truth_scene(const std::filesystem::path& root, const std::map<std::string, Pose>& objects) {
  io::RobiWriter w(root, "Part", 1, true);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.05);
  w.write_cameras(rig);
  Pose T_world_camera = Pose::Identity();
  T_world_camera.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T_world_camera.translation() = Eigen::Vector3d(0, 0, 500);
  Pose T_world_right = T_world_camera;
  T_world_right.translation().x() += rig.baseline_mm;
  w.write_view("view_0", T_world_camera, T_world_right, DepthImage(rig.left.height, rig.left.width, 0.0f), {}, {}, {}, {});
  w.write_objects(objects);
  w.finish();
  return w.scene_dir();
}

// Runs `binfuse detect <args>` and expects exit status 2 with `expected` in its output.
void expect_detect_error(const std::string& args, const std::string& expected) {
  const auto r = run_binfuse("detect " + args);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
}

class CliDetect : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    io::write_ply(dir_->path() / "part.ply", test_part());
    io::write_ply(dir_->path() / "part_m.ply", test_part(0.001f));
    io::write_ply(dir_->path() / "scene.ply", test_scene());
    io::write_ply(dir_->path() / "empty.ply", PointCloud{});
    PointCloud tiny;
    for (int i = 0; i < 50; ++i) tiny.points.emplace_back(0.01f * static_cast<float>(i % 7), 0.01f * static_cast<float>(i / 7), 0.0f);
    io::write_ply(dir_->path() / "tiny.ply", tiny);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string p(const std::string& name) { return (dir_->path() / name).string(); }
  static test::TempDir* dir_;
};
test::TempDir* CliDetect::dir_ = nullptr;

TEST_F(CliDetect, FindsThePartAtItsPose) {
  const auto r = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("scene.ply") +
                             " --viewpoint 0,0,500 --top 3 --out " + p("poses.json") + " --model-cache " + p("part.ppf"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = io::read_json_file(p("poses.json"));
  ASSERT_GE(j["hypotheses"].size(), 1u);
  EXPECT_LE(j["hypotheses"].size(), 3u);
  EXPECT_FALSE(j["model_from_cache"].get<bool>());
  EXPECT_GT(j["stats"]["normals_estimated"].get<int>(), 0);  // the PLY had none
  const Pose T = io::pose_from_json(j["hypotheses"][0]["T_world_object"], "T");
  const Pose Tc = io::pose_from_json(j["hypotheses"][0]["T_camera_object"], "T");
  EXPECT_LT((T.matrix() - Tc.matrix()).norm(), 1e-9);  // a PLY scene: camera = world
  // ADD over the part's vertices, against the pose the scene was made with.
  double add = 0.0;
  const Mesh m = test_part();
  for (const auto& v : m.vertices) add += (T * v.cast<double>() - truth() * v.cast<double>()).norm();
  add /= static_cast<double>(m.vertices.size());
  EXPECT_LT(add, 0.02 * j["diameter_mm"].get<double>()) << r.output;
  EXPECT_GT(j["hypotheses"][0]["score"].get<double>(), 0.0);
  EXPECT_GT(j["hypotheses"][0]["votes"].get<double>(), 0.0);
  // Second run: the trained model comes from the cache.
  const auto again = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("scene.ply") +
                                 " --viewpoint 0,0,500 --top 3 --out " + p("poses2.json") + " --model-cache " + p("part.ppf"));
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(io::read_json_file(p("poses2.json"))["model_from_cache"].get<bool>());
}

TEST_F(CliDetect, TruthLabelsTheHypotheses) {
  const double d = test_part_diameter();
  // Instance 0 at the pose the scene was made with, instance 1 far outside the scene.
  Pose away = truth();
  away.translation().x() += 300.0;
  const auto right = write_truth_scene(dir_->path() / "truth_right", {{"Object_1", truth()}, {"Object_2", away}});
  const auto r = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("scene.ply") + " --truth " +
                             right.string() + " --viewpoint 0,0,500 --top 3 --out " + p("t.json") + " --model-cache " +
                             p("part_t.ppf"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = io::read_json_file(p("t.json"));
  EXPECT_TRUE(std::filesystem::equivalent(j["truth"].get<std::string>(), right)) << j["truth"];
  EXPECT_EQ(j["instances"]["total"].get<int>(), 2);
  EXPECT_TRUE(j["instances"]["visible"].is_null());  // no Sim/visibility.json
  EXPECT_EQ(j["error_metric"].get<std::string>(), "ADD");  // no Sim/scene.json symmetry
  ASSERT_EQ(j["truth_poses"].size(), 2u);
  const Pose T0 = io::pose_from_json(j["truth_poses"][0]["T_world_object"], "truth");
  EXPECT_LT((T0.matrix() - truth().matrix()).norm(), 1e-9);
  EXPECT_TRUE(j["truth_poses"][0]["visible"].get<bool>());
  const auto& top = j["hypotheses"][0];
  EXPECT_TRUE(top["correct"].get<bool>()) << top.dump();
  EXPECT_EQ(top["gt_instance"].get<int>(), 0);
  EXPECT_LT(top["error_mm"].get<double>(), 0.02 * d);
  // One-to-one: instance 0 is taken, instance 1 is 300 mm away, so no other hypothesis is correct.
  for (size_t k = 1; k < j["hypotheses"].size(); ++k) {
    EXPECT_FALSE(j["hypotheses"][k]["correct"].get<bool>());
    EXPECT_TRUE(j["hypotheses"][k]["gt_instance"].is_null());
  }
  EXPECT_NE(r.output.find("correct against 2 ground-truth instances"), std::string::npos) << r.output;

  // The truth moved by 0.2 d: ADD of a pure translation is its length, so the same hypothesis is
  // 0.2 d +- its own error (< 0.02 d) away and not correct (limit 0.1 d).
  Pose moved = truth();
  moved.translation() += 0.2 * d * Eigen::Vector3d(0.6, 0.0, 0.8);
  const auto wrong = write_truth_scene(dir_->path() / "truth_wrong", {{"Object_1", moved}});
  const auto w = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("scene.ply") + " --truth " +
                             wrong.string() + " --viewpoint 0,0,500 --top 3 --out " + p("w.json") + " --model-cache " +
                             p("part_t.ppf"));
  ASSERT_EQ(w.status, 0) << w.output;
  const nlohmann::json jw = io::read_json_file(p("w.json"));
  const auto& top_w = jw["hypotheses"][0];
  EXPECT_FALSE(top_w["correct"].get<bool>()) << top_w.dump();
  EXPECT_TRUE(top_w["gt_instance"].is_null());
  EXPECT_NEAR(top_w["error_mm"].get<double>(), 0.2 * d, 0.02 * d);
  EXPECT_NEAR(jw["correct_below_mm"].get<double>(), 0.1 * d, 1e-6 * d);
}

// F11 (docs/reliability.md): --view and --gt-depth pick and read a ROBI view; with a PLY scene they
// are not used, and each says so on stderr. The result is that of the run without them.
TEST_F(CliDetect, RobiViewFlagsWithAPlySceneWarnThatTheyAreIgnored) {
  const std::string args = "detect --model " + p("part.ply") + " --scene " + p("scene.ply") +
                           " --viewpoint 0,0,500 --top 3 --model-cache " + p("part_ignored.ppf");
  const std::string err = p("ignored.stderr");
  const auto r = test::run_binfuse_stdout(args + " --view 3 --gt-depth --out " + p("ignored.json"), err);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(err);
  const std::string warnings((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(warnings.find("--view 3 is ignored: the scene " + p("scene.ply") +
                          " is a PLY cloud or mesh (--view picks a view of a ROBI scene folder)"),
            std::string::npos)
      << warnings;
  EXPECT_NE(warnings.find("--gt-depth is ignored: the scene " + p("scene.ply") +
                          " is a PLY cloud or mesh (--gt-depth reads a ROBI view's GT_Depth_Raw)"),
            std::string::npos)
      << warnings;
  const auto plain = test::run_binfuse_stdout(args + " --out " + p("plain.json"), err);
  ASSERT_EQ(plain.status, 0) << plain.output;
  std::ifstream again(err);
  const std::string none((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_EQ(none.find("is ignored"), std::string::npos) << none;
  EXPECT_EQ(io::read_json_file(p("ignored.json"))["hypotheses"], io::read_json_file(p("plain.json"))["hypotheses"]);
}

TEST_F(CliDetect, TruthWithoutGroundTruthIsAnError) {
  const std::string args = "--model " + p("part.ply") + " --scene " + p("scene.ply") + " --out " + p("nt.json");
  expect_detect_error(args + " --truth " + p(""), "not a ROBI scene folder");
  const auto none = write_truth_scene(dir_->path() / "truth_none", {});
  expect_detect_error(args + " --truth " + none.string(), "GT_world2obj.json");
}

TEST_F(CliDetect, EmptySceneIsAnError) {
  expect_detect_error("--model " + p("part.ply") + " --scene " + p("empty.ply") + " --out " + p("e.json"), "no points");
  EXPECT_FALSE(std::filesystem::exists(p("e.json")));
}

TEST_F(CliDetect, ZeroHypothesesIsAnError) {
  expect_detect_error("--model " + p("part.ply") + " --scene " + p("scene.ply") + " --top 0 --out " + p("k.json"), "--top");
}

TEST_F(CliDetect, ModelInMetresWarns) {
  const auto r = run_binfuse("detect --model " + p("part_m.ply") + " --scene " + p("scene.ply") + " --out " + p("m.json"));
  EXPECT_NE(r.output.find("metres"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--model-scale 1000"), std::string::npos) << r.output;
  // With the scale given it works again.
  const auto fixed = run_binfuse("detect --model " + p("part_m.ply") + " --model-scale 1000 --scene " + p("scene.ply") +
                                 " --viewpoint 0,0,500 --out " + p("m2.json"));
  ASSERT_EQ(fixed.status, 0) << fixed.output;
  EXPECT_EQ(fixed.output.find("metres"), std::string::npos) << fixed.output;
}

TEST_F(CliDetect, SceneFarSmallerThanTheModelIsAnError) {
  expect_detect_error("--model " + p("part.ply") + " --scene " + p("tiny.ply") + " --out " + p("t.json"), "far smaller");
}

TEST_F(CliDetect, BadFilesAreNamed) {
  expect_detect_error("--model " + p("missing.stl") + " --scene " + p("scene.ply") + " --out " + p("x.json"), "missing.stl");
  std::ofstream(p("bad.ppf")) << "garbage";
  expect_detect_error("--model " + p("bad.ppf") + " --scene " + p("scene.ply") + " --out " + p("x.json"),
                      "not a binfuse PPF model file");
}

}  // namespace
}  // namespace binfuse

namespace binfuse {
namespace {

// bench-detect end to end on one small simulated low bin (top-centre view only, scale 0.25):
// the JSON has table2[low][Gear][single-view] and the totals, a missing fused mesh skips its
// input with a note, and a scene without Sim/ is skipped with a message.
TEST(CliBenchDetect, TableFromASimulatedScene) {
  test::TempDir dir;
  const auto data = dir / "data";
  auto r = test::run_binfuse("simulate --out " + data.string() + " --object Gear --bin low --views 1 --scale 0.25 --seed 5");
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run_binfuse("analytic-scene --out " + data.string() + " --views 1 --scale 0.25");
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run_binfuse("bench-detect --data " + data.string() + " --fused " + (dir / "fused").string() +
                        " --scenes Gear/Scene_1,Analytic/Scene_1 --inputs single-view,psdf --out-json " +
                        (dir / "t2.json").string() + " --cache-dir " + (dir / "models").string() + " --poses-dir " +
                        (dir / "poses").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no Sim/"), std::string::npos) << r.output;
  const nlohmann::json j = io::read_json_file(dir / "t2.json");
  EXPECT_GT(j.value("run_seconds", 0.0), 0.0);  // the whole run's wall time (results.md's phase table)
  ASSERT_TRUE(j["table2"]["low"]["Gear"].contains("single-view")) << j.dump(1);
  ASSERT_TRUE(j["table2"]["total"]["total"].contains("single-view"));
  EXPECT_FALSE(j["table2"]["low"]["Gear"].contains("psdf"));
  const double rate = j["table2"]["low"]["Gear"]["single-view"].get<double>();
  EXPECT_GE(rate, 0.0);
  EXPECT_LE(rate, 100.0);
  const auto& counts = j["counts"]["low"]["Gear"]["single-view"];
  EXPECT_NEAR(rate, 100.0 * counts["matched"].get<double>() / counts["instances"].get<double>(), 1e-9);
  bool psdf_note = false, sim_note = false;
  for (const auto& n : j["notes"]) {
    psdf_note |= n.get<std::string>().find("psdf skipped") != std::string::npos;
    sim_note |= n.get<std::string>().find("Analytic/Scene_1: skipped") != std::string::npos;
  }
  EXPECT_TRUE(psdf_note) << j["notes"].dump();
  EXPECT_TRUE(sim_note) << j["notes"].dump();
  EXPECT_DOUBLE_EQ(j["paper_total_percent"]["psdf"].get<double>(), 64.2);
  // --poses-dir: the run's hypotheses in detect's schema, labelled against the scene's truth.
  const nlohmann::json poses = io::read_json_file(dir / "poses" / "Gear_Scene_1_single-view.json");
  EXPECT_EQ(poses["hypotheses"].size(), j["scenes"][0]["k_0.1"].get<size_t>()) << poses.dump(1);
  EXPECT_EQ(poses["error_metric"].get<std::string>(), "ADD-S");  // the Gear is symmetric
  EXPECT_EQ(poses["truth_poses"].size(), j["scenes"][0]["instances"].get<size_t>());
  EXPECT_EQ(poses["instances"]["visible"].get<int>(), j["scenes"][0]["k_0.5"].get<int>());
  for (const auto& h : poses["hypotheses"]) {
    EXPECT_TRUE(h["correct"].is_boolean());
    EXPECT_GE(h["error_mm"].get<double>(), 0.0);
    EXPECT_EQ(h["correct"].get<bool>(), !h["gt_instance"].is_null());
    EXPECT_EQ(h["correct"].get<bool>(), h["error_mm"].get<double>() < poses["correct_below_mm"].get<double>());
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "poses" / "Gear_Scene_1_psdf.json"));  // skipped input
  // F4 (docs/reliability.md): nonsense settings and missing scenes are refused before any work,
  // and a run in which no detection took place or every one failed is an error instead of a Table 2
  // of 0 % (or an empty one) with exit status 0; --out-json is not written.
  const auto refused = dir / "t2_refused.json";
  struct Case {
    std::string args, named;
  };
  for (const Case& c : {Case{"--scenes Gear/Scene_1 --reference-step 0", "--reference-step"},
                        Case{"--scenes Gear/Scene_1,Gear/Scene_9", "'Gear/Scene_9' does not exist"},
                        Case{"--scenes Gear/Scene_1 --inputs single-view,mesh", "--inputs"},
                        Case{"--scenes Analytic/Scene_1", "no detection ran"},
                        Case{"--scenes Gear/Scene_1 --inputs single-view --floor-margin-mm 1000",
                             "every detection run failed (1 of 1)"}}) {
    r = test::run_binfuse("bench-detect --data " + data.string() + " --cache-dir " + (dir / "models").string() +
                          " --out-json " + refused.string() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(refused)) << c.args;
  }
  // A model whose pair table is over the limit names the flags that change it (it named the library
  // fields ppf.model.sampling_ratio and max_pair_table_mb, for which bench-detect had no flag).
  r = test::run_binfuse("bench-detect --data " + data.string() + " --cache-dir " + (dir / "models_tight").string() +
                        " --out-json " + refused.string() + " --scenes Gear/Scene_1 --inputs single-view --max-pair-table-mb 0.01");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--sampling-ratio: the model "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("above the limit of 0.01 MB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(--max-pair-table-mb)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ppf.model"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(refused));
  // detect on the ROBI folder itself labels against its own GT_world2obj.json.
  const auto scene_dir = data / "Gear" / "Scene_1";
  r = test::run_binfuse("detect --model " + (dir / "models" / "Gear.ppf").string() + " --scene " + scene_dir.string() +
                        " --top 2 --no-icp --out " + (dir / "d.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json d = io::read_json_file(dir / "d.json");
  EXPECT_TRUE(std::filesystem::equivalent(d["truth"].get<std::string>(), scene_dir)) << d["truth"];
  EXPECT_EQ(d["instances"]["visible"].get<int>(), j["scenes"][0]["k_0.5"].get<int>());
  EXPECT_EQ(d["instances"]["total"].get<size_t>(), j["scenes"][0]["instances"].get<size_t>());
  ASSERT_FALSE(d["hypotheses"].empty());
  EXPECT_TRUE(d["hypotheses"][0].contains("correct"));
}

}  // namespace
}  // namespace binfuse
