// Integration: binfuse train-match-model and binfuse nbv on a small simulated scene: the model file
// is the library's (eval::train_match_model), the plan is the library's (nbv::plan_robi_scene), its
// steps hold distinct views starting at the start view, and bad input is refused with the flag named
// and nothing written. binfuse bench-nbv: its dome curve at 3 views is `binfuse fuse --views 0-2`,
// evaluated by `binfuse eval --mesh` and detected by `binfuse bench-detect --inputs psdf`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "binfuse/eval/match_model_training.h"
#include "binfuse/eval/nbv_benchmark.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/nbv/scene_plan.h"
#include "binfuse/sim/sim_writer.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

class CliNbv : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const auto r = test::run_binfuse("simulate --out " + (dir_->path() / "sim").string() +
                                     " --object Gear --bin full --views 6 --scale 0.25 --seed 8");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path scene() { return dir_->path() / "sim" / "Gear" / "Scene_1"; }
  static test::TempDir* dir_;
};
test::TempDir* CliNbv::dir_ = nullptr;

constexpr const char* kQuick = " --voxel-mm 1.5 --truncation-mm 4.5 --ray-stride-px 4";

TEST_F(CliNbv, TrainMatchModelWritesTheLibrarysModelAndCountsItsPixels) {
  const auto file = dir_->path() / "match.json";
  const auto r = test::run_binfuse("train-match-model " + scene().string() + " --pixel-stride 2 --out " + file.string());
  ASSERT_EQ(r.status, 0) << r.output;
  eval::MatchTrainingConfig c;
  c.pixel_stride = 2;
  const eval::MatchTraining t = eval::train_match_model({scene()}, c);
  EXPECT_EQ(io::read_file_bytes(file, "model"), t.model.to_json().dump(1) + "\n");
  EXPECT_EQ(t.model.samples(), t.stats.visible);
  EXPECT_EQ(t.stats.views, 6u);
  EXPECT_GT(t.stats.visible, t.stats.pixels / 2);  // most part points are seen by all three eyes
  EXPECT_LE(t.stats.visible, t.stats.pixels);

  // Independent count of the labels without the visibility filter: the same rule over the parts'
  // pixels (Sim/Mask), edges skipped; the filter can only remove some.
  const io::RobiScene s = io::read_robi_scene(scene());
  size_t candidates = 0, good = 0;
  for (size_t v = 0; v < s.views.size(); ++v) {
    const DepthImage exact = sim::read_sim_exact_depth(s.scene_dir, s.views[v].name, s.rig.depth_unit_mm);
    const DepthImage raw = s.load_depth(v);
    const LabelImage mask = sim::read_sim_mask(s.scene_dir, s.views[v].name);
    for (int y = 1; y + 1 < exact.rows; y += 2)
      for (int x = 1; x + 1 < exact.cols; x += 2) {
        const float z = exact(y, x);
        if (mask(y, x) <= 0 || !is_valid_depth(z)) continue;
        bool edge = false;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
          edge = edge || !is_valid_depth(exact(y + dy, x + dx));
        if (edge || std::abs(exact(y, x + 1) - exact(y, x - 1)) > 4.0f || std::abs(exact(y + 1, x) - exact(y - 1, x)) > 4.0f)
          continue;
        ++candidates;
        good += (is_valid_depth(raw(y, x)) && std::abs(raw(y, x) - z) <= 1.0f) ? 1u : 0u;
      }
  }
  EXPECT_EQ(candidates, t.stats.pixels);
  EXPECT_LE(t.stats.good, good);
  EXPECT_NEAR(static_cast<double>(t.stats.good) / static_cast<double>(t.stats.visible),
              static_cast<double>(good) / static_cast<double>(candidates), 0.1);
}

TEST_F(CliNbv, PlansDistinctViewsFromTheStartViewAsTheLibraryDoes) {
  const auto plan_file = dir_->path() / "plan.json";
  const auto mesh_file = dir_->path() / "nbv.ply";
  const auto r = test::run_binfuse("nbv " + scene().string() + " --budget 3 --start view_2 --out " + plan_file.string() +
                                   " --mesh " + mesh_file.string() + kQuick);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json plan = io::read_json_file(plan_file);
  ASSERT_EQ(plan["steps"].size(), 3u);
  EXPECT_EQ(plan["steps"][0]["view"], "view_2");
  std::set<std::string> views;
  for (const auto& s : plan["steps"]) views.insert(s["view"].get<std::string>());
  EXPECT_EQ(views.size(), 3u);
  EXPECT_TRUE(std::filesystem::exists(mesh_file));

  nbv::ScenePlanConfig c;
  c.plan.budget_views = 3;
  c.start_view = "view_2";
  c.plan.utility.ray_stride_px = 4;
  c.fusion.grid.voxel_size_mm = 1.5;
  c.fusion.integration.truncation_mm = 4.5;
  const nbv::ScenePlan lib = nbv::plan_robi_scene(io::read_robi_scene(scene()), c);
  ASSERT_EQ(lib.plan.steps.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(plan["steps"][i]["view"], lib.plan.steps[i].name);
    EXPECT_DOUBLE_EQ(plan["steps"][i]["predicted_bits"].get<double>(), lib.plan.steps[i].predicted_bits);
  }
  EXPECT_EQ(plan["mesh_vertices"].get<size_t>(), lib.mesh.vertices.size());
}

TEST_F(CliNbv, BenchNbvCurvesStartAtTheTopViewAndTheDomeCurveIsTheFusionOfItsFirstViews) {
  const auto out = dir_->path() / "bench_nbv.json";
  const std::string cache = " --cache-dir " + (dir_->path() / "models").string();
  const auto r = test::run_binfuse("bench-nbv --data " + (dir_->path() / "sim").string() + " --work " +
                                   (dir_->path() / "bench_nbv_work").string() + " --out-json " + out.string() +
                                   " --checkpoints 1,3 --voxel-mm 1.5 --truncation-mm 4.5 --ray-stride-px 4" + cache);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = io::read_json_file(out);
  const auto& row = j["scenes"][0];
  ASSERT_EQ(row["curves"].size(), 9u);  // nbv, dome, 5 random, coverage, oracle
  // Every order the run made is pooled under its name of eval::kNbvStrategies, in that list's order.
  std::vector<std::string> made, listed;
  for (const auto& c : row["curves"])
    if (made.empty() || made.back() != c["strategy"].get<std::string>()) made.push_back(c["strategy"].get<std::string>());
  for (const auto& s : eval::kNbvStrategies) {
    listed.emplace_back(s.name);
    EXPECT_FALSE(j["curves"][s.name]["total"].empty()) << s.name;
  }
  EXPECT_EQ(made, listed);
  for (const auto& c : row["curves"]) {
    EXPECT_EQ(c["order"][0], 0) << c["strategy"];
    ASSERT_EQ(c["points"].size(), 2u);
    // One view fused: every order has the same mesh.
    EXPECT_DOUBLE_EQ(c["points"][0]["completeness_pct"].get<double>(),
                     row["curves"][0]["points"][0]["completeness_pct"].get<double>());
    EXPECT_EQ(c["points"][0]["detection_matched"], row["curves"][0]["points"][0]["detection_matched"]) << c["strategy"];
  }
  // The dome curve at 3 views is `binfuse fuse --views 0-2` evaluated against all views' truth.
  const auto mesh = dir_->path() / "dome3.ply";
  ASSERT_EQ(test::run_binfuse("fuse " + scene().string() + " --method psdf --views 0-2 --voxel-mm 1.5 --truncation-mm 4.5 --out " +
                              mesh.string()).status, 0);
  const auto ej = dir_->path() / "dome3.json";
  ASSERT_EQ(test::run_binfuse("eval " + scene().string() + " --mesh " + mesh.string() + " --json " + ej.string()).status, 0);
  const nlohmann::json e = io::read_json_file(ej);
  const auto& dome = row["curves"][1];
  ASSERT_EQ(dome["strategy"], "dome");
  EXPECT_NEAR(dome["points"][1]["completeness_pct"].get<double>(), e["methods"].begin().value()["completeness_pct"].get<double>(), 1e-9);
  EXPECT_NEAR(dome["points"][1]["mean_distance_mm"].get<double>(), e["methods"].begin().value()["mean_distance_mm"].get<double>(), 1e-9);
  // Its detection is `binfuse bench-detect --inputs psdf` on that mesh with the same settings and
  // models: the same instances found among the same k.
  const auto fused = dir_->path() / "fused" / "Gear" / "Scene_1";
  std::filesystem::create_directories(fused);
  std::filesystem::copy_file(mesh, fused / "psdf.ply");
  const auto dj = dir_->path() / "detect3.json";
  const auto d = test::run_binfuse("bench-detect --data " + (dir_->path() / "sim").string() + " --fused " +
                                   (dir_->path() / "fused").string() + " --inputs psdf --out-json " + dj.string() + cache);
  ASSERT_EQ(d.status, 0) << d.output;
  EXPECT_TRUE(io::read_json_file(dj)["failed_runs"].empty()) << io::read_json_file(dj)["failed_runs"];
  const nlohmann::json det = io::read_json_file(dj)["scenes"][0];
  ASSERT_TRUE(dome["points"][1].contains("detection_matched")) << dome["points"][1];
  // Both ran the detector (at this scale both find none, so a detector that failed would look the
  // same by its counts): no failure on either side.
  EXPECT_FALSE(dome["points"][1].contains("detection_failure")) << dome["points"][1];
  EXPECT_FALSE(dome["points"][0].contains("detection_failure")) << dome["points"][0];
  EXPECT_EQ(dome["points"][1]["detection_matched"].get<int>(), det["psdf"]["matched_0.5"].get<int>());
  EXPECT_EQ(dome["points"][1]["detection_instances"].get<int>(), det["k_0.5"].get<int>());
  // k by hand: the instances with visib_fract >= 0.5 in the top-centre view.
  const nlohmann::json vis = io::read_json_file(scene() / "Sim" / "visibility.json");
  const std::string top = io::read_json_file(scene() / "Sim" / "scene.json")["top_centre_view"].get<std::string>();
  int k = 0;
  for (const auto& [name, o] : vis[top].items()) k += o["visib_fract"].get<double>() >= 0.5 ? 1 : 0;
  EXPECT_GT(k, 0);
  EXPECT_EQ(dome["points"][1]["detection_instances"].get<int>(), k);
  EXPECT_DOUBLE_EQ(dome["points"][1]["detection_pct"].get<double>(),
                   100.0 * dome["points"][1]["detection_matched"].get<double>() / k);
  // The pooled dome point of this one scene is its rate.
  EXPECT_DOUBLE_EQ(j["curves"]["dome"]["total"][1]["detection_pct"].get<double>(),
                   dome["points"][1]["detection_pct"].get<double>());
  // A second run reuses the per-scene file as it is (with its detection, even with --no-detection).
  const auto again = test::run_binfuse("bench-nbv --data " + (dir_->path() / "sim").string() + " --work " +
                                       (dir_->path() / "bench_nbv_work").string() + " --out-json " + out.string() +
                                       " --checkpoints 1,3 --voxel-mm 1.5 --truncation-mm 4.5 --no-detection --plots " +
                                       (dir_->path() / "img").string());
  EXPECT_NE(again.output.find("reused"), std::string::npos) << again.output;
  EXPECT_EQ(io::read_json_file(out)["curves"]["dome"]["total"][1]["detection_pct"],
            j["curves"]["dome"]["total"][1]["detection_pct"]);
  // --plots: completeness and detection of the scene's bin type and of all bins (docs/nbv.md's pictures).
  const std::string bin = row["bin"].get<std::string>();
  for (const std::string& name : {"completeness_" + bin, "detection_" + bin, std::string("completeness_total"),
                                 std::string("detection_total")})
    EXPECT_TRUE(std::filesystem::exists(dir_->path() / "img" / ("nbv_" + name + ".png"))) << name << "\n" << again.output;
  const std::string other = bin == "full" ? "low" : "full";  // no scene of the other bin type: no plot of it
  EXPECT_FALSE(std::filesystem::exists(dir_->path() / "img" / ("nbv_completeness_" + other + ".png")));
  // A --plots that is a file is refused before any scene runs, naming the flag.
  const auto file = dir_->path() / "a_file";
  { std::ofstream(file) << "x"; }
  const auto bad = test::run_binfuse("bench-nbv --data " + (dir_->path() / "sim").string() + " --work " +
                                     (dir_->path() / "bench_nbv_work2").string() + " --out-json " +
                                     (dir_->path() / "b.json").string() + " --plots " + file.string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--plots"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir_->path() / "bench_nbv_work2"));
}

TEST_F(CliNbv, BadInputIsRefusedWithTheFlagNamedAndNothingWritten) {
  const auto out = dir_->path() / "bad.json";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c : {Case{"--budget 0", "--budget"}, Case{"--budget 99", "--budget"},
                        Case{"--method tsdf", "--method"}, Case{"--start view_99", "--start"},
                        Case{"--roi-mm 1,2,3", "--roi-mm"}, Case{"--min-baseline-mm -5", "--min-baseline-mm"}}) {
    const auto r = test::run_binfuse("nbv " + scene().string() + " --out " + out.string() + " " + c.args + kQuick);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.flag), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    if (c.flag == "--min-baseline-mm") {  // in words, not the field's name (F10)
      EXPECT_NE(r.output.find("--min-baseline-mm: the minimum baseline between views must be >= 0 mm"), std::string::npos)
          << r.output;
    }
  }
  const auto r = test::run_binfuse("nbv " + (dir_->path() / "missing").string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// F3 (docs/reliability.md): the output paths are checked before the planning, so a --mesh that
// cannot be written no longer fails after the plan was written over an existing one.
TEST_F(CliNbv, BadOutputPathsAreRefusedBeforeThePlanIsWritten) {
  const auto plan = dir_->path() / "keep_plan.json";
  const auto file = dir_->path() / "a_file.json";
  std::ofstream(file) << "a file, not a folder";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c : {Case{"--out " + plan.string() + " --mesh " + (file / "m.ply").string(), "--mesh"},
                        Case{"--out " + plan.string() + " --mesh " + (dir_->path() / "m.txt").string(), "--mesh"},
                        Case{"--out " + (file / "plan.json").string(), "--out"},
                        Case{"--out " + (dir_->path() / "plan.txt").string(), "--out"}}) {
    std::ofstream(plan, std::ios::trunc) << "precious";
    const auto r = test::run_binfuse("nbv " + scene().string() + " --budget 2 " + c.args + kQuick);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.flag), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(io::read_file_bytes(plan, "plan"), "precious") << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir_->path() / "m.txt"));
    EXPECT_FALSE(std::filesystem::exists(dir_->path() / "plan.txt"));
  }
}

}  // namespace
}  // namespace binfuse
