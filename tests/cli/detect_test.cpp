// End to end: binfuse detect on PLY clouds written here (an asymmetric part of three boxes at a
// known pose on a floor), and its answers to bad input (empty scene, K = 0, a model in metres, a
// scene far smaller than the model): "error: ..." with exit status 2, or a warning.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"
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

TEST_F(CliDetect, EmptySceneIsAnError) {
  const auto r = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("empty.ply") + " --out " + p("e.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no points"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(p("e.json")));
}

TEST_F(CliDetect, ZeroHypothesesIsAnError) {
  const auto r = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("scene.ply") + " --top 0 --out " + p("k.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--top"), std::string::npos) << r.output;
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
  const auto r = run_binfuse("detect --model " + p("part.ply") + " --scene " + p("tiny.ply") + " --out " + p("t.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("far smaller"), std::string::npos) << r.output;
}

TEST_F(CliDetect, BadFilesAreNamed) {
  const auto r = run_binfuse("detect --model " + p("missing.stl") + " --scene " + p("scene.ply") + " --out " + p("x.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("missing.stl"), std::string::npos) << r.output;
  std::ofstream(p("bad.ppf")) << "garbage";
  const auto b = run_binfuse("detect --model " + p("bad.ppf") + " --scene " + p("scene.ply") + " --out " + p("x.json"));
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_NE(b.output.find("not a binfuse PPF model file"), std::string::npos) << b.output;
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
                        (dir / "t2.json").string() + " --cache-dir " + (dir / "models").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no Sim/"), std::string::npos) << r.output;
  const nlohmann::json j = io::read_json_file(dir / "t2.json");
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
}

}  // namespace
}  // namespace binfuse
