// Integration: binfuse eval on a small simulated scene (fuse + evaluate, a given mesh, bad input)
// and the tiny reconstruction benchmark end to end (2 scenes, few views, 0.25 scale).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>

#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"
#include "binfuse/stereo/inlier_training.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using test::run_binfuse;

TEST(CliEval, FusesEvaluatesAndRefusesBadInput) {
  test::TempDir dir;
  const std::string root = (dir.path() / "sim").string();
  auto r = run_binfuse("simulate --out " + root + " --object Zigzag --bin low --views 5 --scale 0.25 --seed 11");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string scene = root + "/Zigzag/Scene_1";
  const std::string json = (dir.path() / "eval.json").string();
  r = run_binfuse("eval " + scene + " --methods tsdf,tsdf-wthr,psdf --voxel-mm 1 --truncation-mm 3 --mesh-dir " +
                  dir.path().string() + " --convergence-every 2 --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf-wthr"), std::string::npos) << r.output;
  const nlohmann::json j = io::read_json_file(json);
  EXPECT_EQ(j["bin"], "low");
  EXPECT_EQ(j["category"], "large_size");
  for (const std::string m : {"tsdf", "tsdf-wthr", "psdf"}) {
    const auto& mj = j["methods"][m];
    // A matte sheet-metal bracket seen from 5 views: most of it is within 2 mm.
    EXPECT_LT(mj["mean_distance_mm"].get<double>(), 1.0) << m;
    EXPECT_GT(mj["completeness_pct"].get<double>(), 15.0) << m;
    EXPECT_EQ(mj["convergence"].size(), 3u) << m;  // after 2, 4 and 5 views
  }
  // W_thr and the PSDF gate drop surface: never more complete than plain TSDF.
  EXPECT_LE(j["methods"]["tsdf-wthr"]["completeness_pct"].get<double>(),
            j["methods"]["tsdf"]["completeness_pct"].get<double>() + 1e-9);

  // The written TSDF mesh evaluated on its own gives the same numbers.
  const std::string tsdf_mesh = (dir.path() / "tsdf.ply").string();
  const std::string json2 = (dir.path() / "mesh.json").string();
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + " --json " + json2);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NEAR(io::read_json_file(json2)["methods"]["tsdf"]["mean_distance_mm"].get<double>(),
              j["methods"]["tsdf"]["mean_distance_mm"].get<double>(), 1e-9);
  // Per instance: every instance's samples and reached samples add up to the scene's.
  for (const std::string m : {"tsdf", "psdf"}) {
    const auto& mj = j["methods"][m];
    size_t samples = 0, reached = 0;
    ASSERT_FALSE(mj["instances"].empty()) << m;
    for (const auto& i : mj["instances"]) {
      samples += i["truth_samples"].get<size_t>();
      reached += i["truth_samples_reached"].get<size_t>();
      EXPECT_EQ(i["object"], "Object_" + std::to_string(i["label"].get<int>()));
    }
    EXPECT_EQ(samples, mj["truth_samples"].get<size_t>()) << m;
    EXPECT_EQ(reached, mj["truth_samples_reached"].get<size_t>()) << m;
  }
  // Several meshes against one truth: each as evaluated alone, named after its file.
  const std::string psdf_mesh = (dir.path() / "psdf.ply").string();
  const std::string json3 = (dir.path() / "meshes.json").string();
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + "," + psdf_mesh + " --json " + json3);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json both = io::read_json_file(json3)["methods"];
  ASSERT_EQ(both.size(), 2u);
  for (const std::string m : {"tsdf", "psdf"}) {
    EXPECT_NEAR(both[m]["mean_distance_mm"].get<double>(), j["methods"][m]["mean_distance_mm"].get<double>(), 1e-9);
    EXPECT_EQ(both[m]["truth_samples_reached"], j["methods"][m]["truth_samples_reached"]) << m;
  }
  // A path with a comma in it is one mesh (it was split at the comma and refused as missing), and
  // --mesh may be repeated: the same numbers as above.
  std::filesystem::create_directories(dir.path() / "a,b");
  std::filesystem::copy_file(psdf_mesh, dir.path() / "a,b" / "psdf.ply");
  const std::string json4 = (dir.path() / "comma.json").string();
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + " --mesh " + (dir.path() / "a,b" / "psdf.ply").string() +
                  " --json " + json4);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json comma = io::read_json_file(json4)["methods"];
  ASSERT_EQ(comma.size(), 2u) << comma.dump(1);
  for (const std::string m : {"tsdf", "psdf"})
    EXPECT_EQ(comma[m]["mean_distance_mm"], both[m]["mean_distance_mm"]) << m;
  // A missing file in the list is named; a mesh given twice is refused (results are keyed by name).
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + "," + (dir.path() / "nope.ply").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nope.ply"), std::string::npos) << r.output;
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + "," + tsdf_mesh);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("given twice"), std::string::npos) << r.output;

  // Bad input: a mesh in metres (warning), an empty mesh, no ground truth, both or neither option.
  Mesh metres = io::read_ply_mesh(tsdf_mesh);
  for (auto& v : metres.vertices) v *= 0.001f;
  io::write_ply(dir.path() / "metres.ply", metres);
  r = run_binfuse("eval " + scene + " --mesh " + (dir.path() / "metres.ply").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("wrong units"), std::string::npos) << r.output;
  io::write_ply(dir.path() / "empty.ply", Mesh{});
  r = run_binfuse("eval " + scene + " --mesh " + (dir.path() / "empty.ply").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no vertex"), std::string::npos) << r.output;
  r = run_binfuse("eval " + scene);
  EXPECT_EQ(r.status, 2) << r.output;
  r = run_binfuse("eval " + scene + " --methods tsdf,bogus");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bogus"), std::string::npos) << r.output;
  // A real-layout scene without Sim/ and without GT_Depth_Raw has no ground truth.
  std::filesystem::remove_all(std::filesystem::path(scene) / "Sim");
  std::filesystem::remove_all(std::filesystem::path(scene) / "GT_Depth_Raw");
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no ground truth"), std::string::npos) << r.output;
  // The missing mesh is found before the truth is looked for.
  r = run_binfuse("eval " + scene + " --mesh " + tsdf_mesh + "," + (dir.path() / "nope.ply").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nope.ply"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("no ground truth"), std::string::npos) << r.output;
}

// F8 (docs/reliability.md): eval's warnings are printed once, on stderr. The wrong-units warning of a
// mesh 1.4 mm across came twice (spdlog's line, then "warning: …" again after the table), and so
// would an empty mesh's; stdout holds the table alone.
TEST(CliEval, EachWarningIsPrintedOnceOnStderr) {
  test::TempDir dir;
  const std::string root = (dir.path() / "sim").string();
  auto r = run_binfuse("simulate --out " + root + " --object Zigzag --bin low --views 2 --scale 0.25 --seed 11");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string scene = root + "/Zigzag/Scene_1";
  const std::string tiny = (dir.path() / "tiny.ply").string();
  io::write_bytes_atomically(tiny, std::string("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                               "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"));
  const auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::string stderr_file = (dir.path() / "stderr.txt").string();
  std::string out;  // stdout of the last run_split; its stderr is the result's output
  const auto run_split = [&](const std::string& args) {
    test::CliResult split = test::run_binfuse_stdout(args, stderr_file);
    out = split.output;
    split.output = io::read_file_bytes(stderr_file, "stderr");
    return split;
  };
  r = run_split("eval " + scene + " --mesh " + tiny);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "is it in the wrong units (binfuse works in mm)?"), 1u) << r.output;
  EXPECT_EQ(count(r.output, "tiny: its extent (1.414) is "), 1u) << r.output;
  EXPECT_NE(out.find("method "), std::string::npos) << out;
  EXPECT_EQ(out.find("wrong units"), std::string::npos) << out;
  // A method whose gate keeps nothing gives an empty mesh: said once too.
  r = run_split("eval " + scene + " --methods tsdf-wthr --weight-threshold 1000 --voxel-mm 4 --truncation-mm 12");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "tsdf-wthr gave an empty mesh"), 1u) << r.output;
  EXPECT_NE(out.find("tsdf-wthr "), std::string::npos) << out;
  EXPECT_EQ(out.find("empty mesh"), std::string::npos) << out;
}

TEST(CliEval, RealLayoutSceneIsEvaluatedAgainstTheTsdfOfItsGtDepth) {
  // The analytic bin in the ROBI layout has no Sim/ folder: its truth is the TSDF mesh of
  // GT_Depth_Raw (here the exact depth), as the paper does for ROBI. Raw depth: 0.15 mm noise and
  // 1 % outliers, so a 1.5 mm TSDF of it lies within a few tenths of a mm and covers the truth.
  test::TempDir dir;
  auto r = run_binfuse("analytic-scene --out " + dir.path().string() + " --views 6 --scale 0.25");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string scene = (dir.path() / "Analytic" / "Scene_1").string();
  const std::string mesh = (dir.path() / "tsdf.ply").string(), json = (dir.path() / "e.json").string();
  r = run_binfuse("fuse " + scene + " --method tsdf --voxel-mm 1.5 --truncation-mm 4.5 --out " + mesh);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_binfuse("eval " + scene + " --mesh " + mesh + " --sample-spacing-mm 0.75 --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = io::read_json_file(json);
  EXPECT_EQ(j["truth"], "TSDF of GT_Depth_Raw");
  const auto& m = j["methods"]["tsdf"];
  EXPECT_LT(m["mean_distance_mm"].get<double>(), 0.5);
  EXPECT_GT(m["completeness_pct"].get<double>(), 95.0);
  EXPECT_LT(m["outlier_pct_of_vertices"].get<double>(), 5.0);

  // F6 (docs/reliability.md): a truth sample spacing that would need far more samples than is sane
  // is refused naming the flag and a spacing that fits (it used to end in "error: std::bad_alloc").
  const std::string refused = (dir.path() / "refused.json").string();
  r = run_binfuse("eval " + scene + " --mesh " + mesh + " --sample-spacing-mm 1e-5 --json " + refused);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --sample-spacing-mm: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("use the default 0.25 mm"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(refused));
  // And std::bad_alloc itself: under a 600 MB address-space limit the finest spacing the check lets
  // through (about 5e7 samples, 800 MB) cannot be allocated; main says that memory ran out and which
  // flags need less, instead of a bare "error: std::bad_alloc".
  const auto at = r.output.find("no less than ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string finest = r.output.substr(at + 13, r.output.find(" mm", at) - at - 13);
  const std::string command = "ulimit -v 600000; " + std::string(BINFUSE_BINARY_PATH) + " eval " + scene + " --mesh " +
                              mesh + " --sample-spacing-mm " + finest + " 2>&1";
  const test::CliResult limited = test::run_shell(command);
  const std::string& output = limited.output;
  ASSERT_NE(limited.status, -1) << output;  // exited, not killed
  EXPECT_EQ(limited.status, 2) << output;
  EXPECT_NE(output.find("error: binfuse eval: out of memory"), std::string::npos) << output;
  EXPECT_NE(output.find("use a coarser --voxel-mm or --sample-spacing-mm"), std::string::npos) << output;
  EXPECT_NE(output.find("--max-memory-mb"), std::string::npos) << output;
}

// The preset fills what the command line leaves open, and a flag overrides it: read back from the
// bench.json each run records before its phase (the report phase of an empty folder then stops).
TEST(CliBenchRecon, ThePresetFillsWhatTheCommandLineLeavesOpen) {
  test::TempDir dir;
  const auto recorded = [&](const std::string& name, const std::string& flags) {
    const std::string work = (dir.path() / name).string();
    const auto r = run_binfuse("bench-recon --work " + work + " --out " + (dir.path() / "docs").string() +
                               " --parts Gear --full-bins 1 --low-bins 0 --phase report " + flags);
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("no per-scene results"), std::string::npos) << r.output;
    return io::read_json_file(dir.path() / name / "bench.json");
  };
  const nlohmann::json paper = recorded("paper", "--preset paper");
  EXPECT_EQ(paper["scale"], 1.0);
  EXPECT_EQ(paper["voxel_size_mm"], 0.5);
  EXPECT_EQ(paper["truncation_mm"], 1.5);
  EXPECT_EQ(paper["sdf_distance"], "incidence");
  const nlohmann::json quick = recorded("quick", "--preset quick");
  EXPECT_EQ(quick["scale"], 0.25);
  EXPECT_EQ(quick["voxel_size_mm"], 1.5);
  EXPECT_EQ(quick["truncation_mm"], 4.5);
  EXPECT_EQ(quick["sdf_distance"], "projective");
  const nlohmann::json given =
      recorded("given", "--preset paper --scale 0.5 --voxel-mm 1 --truncation-mm 3 --sdf-distance projective");
  EXPECT_EQ(given["scale"], 0.5);
  EXPECT_EQ(given["voxel_size_mm"], 1.0);
  EXPECT_EQ(given["truncation_mm"], 3.0);
  EXPECT_EQ(given["sdf_distance"], "projective");
  // A folder of the paper preset's distance is not resumed with the other one.
  const auto r = run_binfuse("bench-recon --work " + (dir.path() / "paper").string() +
                             " --parts Gear --full-bins 1 --low-bins 0 --phase report --preset paper --sdf-distance projective");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(R"(sdf_distance "incidence" (this run: "projective"))"), std::string::npos) << r.output;
  EXPECT_EQ(io::read_json_file(dir.path() / "paper" / "bench.json"), paper);
}

TEST(CliBenchRecon, TinyBenchmarkRunsEndToEnd) {
  test::TempDir dir;
  const std::string work = (dir.path() / "work").string(), out = (dir.path() / "docs").string();
  const std::string common = " --work " + work + " --out " + out +
                             " --preset quick --parts Gear --full-bins 2 --low-bins 0 --scene-views 4 --no-sweep"
                             " --voxel-mm 1.5 --truncation-mm 4.5 --convergence-every 2 --commit test";
  auto r = run_binfuse("bench-recon" + common);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = io::read_json_file(dir.path() / "docs" / "results.json");
  // Scene 1 trains, scene 2 is the test split.
  ASSERT_TRUE(j["table1"]["full"]["high_gloss"].contains("psdf")) << j.dump(1);
  for (const std::string m : {"tsdf", "tsdf-wthr", "psdf", "psdf-const-pi", "psdf-const-tau"}) {
    const auto& cell = j["table1"]["total"]["all"][m];
    EXPECT_EQ(cell["scenes"], 1) << m;
    EXPECT_TRUE(cell["mean_distance_mm"].is_number()) << m;
    EXPECT_TRUE(j["convergence"]["full"].contains(m)) << m;
  }
  EXPECT_EQ(j["train"]["train_scenes"][0], "Gear_Scene_1");
  // The train split's inlier model is the library's training of scene 1, saved as is.
  stereo::InlierTrainingConfig training;
  training.inputs = {dir.path() / "work" / "data" / "Gear" / "Scene_1"};
  EXPECT_EQ(io::read_file_bytes(dir.path() / "work" / "train" / "inlier_model.json", "model"),
            stereo::train_inlier_model(training).model.to_json());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "docs" / "results.md"));
  // The run time of every phase, as the phases measured it.
  const std::string md = io::read_file_bytes(dir.path() / "docs" / "results.md", "results.md");
  EXPECT_NE(md.find("## Run time per phase"), std::string::npos);
  // The quick preset's distance is named with the fusion settings.
  EXPECT_NE(md.find("Fusion: 1.5 mm voxels, truncation 4.5 mm, projective signed distance, W_thr 3.0;"), std::string::npos)
      << md.substr(0, 2000);
  for (const std::string phase : {"simulate", "train", "test"}) {
    EXPECT_NE(md.find("| " + phase + " | 1 | "), std::string::npos) << phase;
    EXPECT_GT(j["recon_phase_seconds"][phase]["seconds"].get<double>(), 0.0) << phase;
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "docs" / "img" / "results_convergence_full.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "work" / "fused" / "Gear" / "Scene_2" / "psdf.ply"));
  // Scenes copied without their part's model: the simulate phase reuses them and writes the model
  // again, the same bytes, without simulating anything.
  const auto model = dir.path() / "work" / "data" / "Object_models" / "Gear.stl";
  const std::string model_bytes = io::read_file_bytes(model, "model");
  const auto scene_json = dir.path() / "work" / "data" / "Gear" / "Scene_1" / "Sim" / "scene.json";
  const auto scene_stamp = std::filesystem::last_write_time(scene_json);
  std::filesystem::remove(model);
  r = run_binfuse("bench-recon" + common + " --phase simulate");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 scenes reused"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote the missing object model"), std::string::npos) << r.output;
  EXPECT_EQ(io::read_file_bytes(model, "model"), model_bytes);
  EXPECT_EQ(std::filesystem::last_write_time(scene_json), scene_stamp);
  // A second run reuses the data set, and report alone re-merges.
  r = run_binfuse("bench-recon" + common + " --phase report");
  EXPECT_EQ(r.status, 0) << r.output;
  r = run_binfuse("bench-recon" + common + " --phase test --shard 2/2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;
  // Resuming: the finished scenes are kept (the results file is not rewritten).
  const auto results = dir.path() / "work" / "results" / "Gear_Scene_2.json";
  const auto stamp = std::filesystem::last_write_time(results);
  r = run_binfuse("bench-recon" + common + " --phase test");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("1 test scenes already evaluated"), std::string::npos) << r.output;
  EXPECT_EQ(std::filesystem::last_write_time(results), stamp);
  // The same work folder with another voxel size is refused, naming what differs.
  std::string other = common;
  other.replace(other.find("--voxel-mm 1.5"), 14, "--voxel-mm 1.0");
  r = run_binfuse("bench-recon" + other + " --phase test");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("another configuration"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("voxel_size_mm 1.5"), std::string::npos) << r.output;
  EXPECT_EQ(std::filesystem::last_write_time(results), stamp);
}

}  // namespace
}  // namespace binfuse
