// End to end: binfuse report on a small simulated scene fused and evaluated here. The HTML holds
// the numbers of the evaluation JSON, the pictures, and a viewer payload whose meshes respect the
// triangle budget (decoded here); headless Chromium opens it offline and sees the viewer draw.
// Folders with missing parts still give a report listing them; nonsense options are refused.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "binfuse/io/json_util.h"
#include "binfuse/report/results_report.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using test::run_binfuse;
namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}


template <typename T>
std::vector<T> decode_array(const std::string& b64) {
  const auto bytes = test::base64_decode(b64);
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// The viewer payloads of a report (the JSON inside <script class="binfuse-viewer-data">).
std::vector<nlohmann::json> viewer_payloads(const std::string& html) {
  std::vector<nlohmann::json> out;
  const std::string open = "class=\"binfuse-viewer-data\">";
  for (size_t at = html.find(open); at != std::string::npos; at = html.find(open, at + 1)) {
    const size_t from = at + open.size(), to = html.find("</script>", from);
    std::string json = html.substr(from, to - from);
    for (size_t k = json.find("<\\/"); k != std::string::npos; k = json.find("<\\/", k)) json.erase(k + 1, 1);
    out.push_back(nlohmann::json::parse(json));
  }
  return out;
}

class CliReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    const fs::path root = dir_->path();
    auto r = run_binfuse(fmt::format("simulate --out {}/data --object Zigzag --bin low --views 4 --scale 0.25 --seed 5",
                                     root.string()));
    ASSERT_EQ(r.status, 0) << r.output;
    r = run_binfuse(fmt::format("eval {0}/data/Zigzag/Scene_1 --methods tsdf,psdf --voxel-mm 2 --truncation-mm 6 "
                                "--mesh-dir {0} --convergence-every 2 --json {0}/eval.json",
                                root.string()));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static test::TempDir* dir_;
};
test::TempDir* CliReport::dir_ = nullptr;

TEST_F(CliReport, HoldsTheNumbersPicturesAndADecimatedViewer) {
  const fs::path root = dir_->path();
  const fs::path html_path = root / "report.html";
  const auto r = run_binfuse(fmt::format("report {} --out {} --max-triangles 3000", root.string(), html_path.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = read_text(html_path);
  const nlohmann::json e = io::read_json_file(root / "eval.json");
  // Table 1 and the scene table carry the evaluation's figures (3 decimals).
  for (const std::string m : {"tsdf", "psdf"}) {
    const std::string mean = fmt::format("{:.3f}", e["methods"][m]["mean_distance_mm"].get<double>());
    EXPECT_GE(count_of(html, "<td>" + mean + "</td>"), 2u) << m << " " << mean;
  }
  EXPECT_NE(html.find("Reconstruction (Table 1)"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"paper\">0.34</td>"), std::string::npos);  // the paper's PSDF beside ours
  EXPECT_NE(html.find("Convergence, low bins"), std::string::npos);
  EXPECT_NE(html.find("Sparsification (view_0)"), std::string::npos);
  // Pattern, raw depth, confidence | error, depth error, sigma.
  EXPECT_EQ(count_of(html, "src=\"data:image/png;base64,"), 5u);
  // Missing parts are listed, not fatal.
  EXPECT_NE(html.find("detect/table2.json: no detection results"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // nothing from outside

  const auto payloads = viewer_payloads(html);
  ASSERT_EQ(payloads.size(), 1u);
  const auto& panels = payloads[0]["panels"];
  ASSERT_EQ(panels.size(), 3u);  // TSDF, PSDF, truth
  EXPECT_EQ(panels[0]["method"], "tsdf");
  EXPECT_EQ(panels[1]["method"], "psdf");
  EXPECT_EQ(panels[2]["method"], "truth");
  for (const auto& p : panels) {
    const auto positions = decode_array<float>(p["mesh"]["positions"].get<std::string>());
    const auto indices = decode_array<uint32_t>(p["mesh"]["indices"].get<std::string>());
    const size_t vertices = positions.size() / 3;
    EXPECT_EQ(vertices, p["mesh"]["vertices"].get<size_t>());
    EXPECT_EQ(indices.size() / 3, p["mesh"]["triangles"].get<size_t>());
    EXPECT_LE(indices.size() / 3, 3000u) << p["method"];
    // Decimated meshes keep a good share of the budget; small ones come unchanged.
    if (p["full_triangles"].get<size_t>() > 3000u) EXPECT_GT(indices.size() / 3, 600u) << p["method"];
    else EXPECT_EQ(indices.size() / 3, p["full_triangles"].get<size_t>()) << p["method"];
    for (const uint32_t i : indices) ASSERT_LT(i, vertices);
    if (p["method"] == "truth") continue;
    // Distances to the truth: finite, non-negative, and most of the fused surface within 2 mm.
    const auto d = decode_array<float>(p["mesh"]["scalars"]["distance_to_truth_mm"].get<std::string>());
    ASSERT_EQ(d.size(), vertices);
    size_t near = 0, finite = 0;
    for (const float v : d) {
      if (!std::isfinite(v)) continue;
      ++finite;
      EXPECT_GE(v, 0.0f);
      if (v < 2.0f) ++near;
    }
    EXPECT_GT(near, finite / 2) << p["method"];
  }
  // The PSDF panel has sigma and inlier probability in range.
  const auto pi = decode_array<float>(panels[1]["mesh"]["scalars"]["inlier_probability"].get<std::string>());
  ASSERT_FALSE(pi.empty());
  for (const float v : pi) {
    if (std::isfinite(v)) {
      ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << v;
    }
  }
  EXPECT_NE(html.find("vertex clustering"), std::string::npos);  // decimation noted
  EXPECT_NE(html.find("<a href=\"psdf.ply\">"), std::string::npos);  // full resolution linked, relative
}

// Poses files (detect --truth's schema) are drawn on their input's panel with their labels, and
// counted in the per-scene detection table.
TEST_F(CliReport, DrawsDetectedPosesWithTheirLabels) {
  const fs::path root = dir_->path() / "with_poses";
  fs::create_directories(root / "detect" / "poses");
  fs::create_directory_symlink(dir_->path() / "data", root / "data");
  fs::copy_file(dir_->path() / "psdf.ply", root / "psdf.ply");
  fs::copy_file(dir_->path() / "eval.json", root / "eval.json");
  const nlohmann::json gt = io::read_json_file(root / "data" / "Zigzag" / "Scene_1" / "GT_world2obj.json");
  const auto first = gt.begin().value();
  nlohmann::json wrong = first;
  wrong[3] = first[3].get<double>() + 40.0;  // 40 mm off in x
  const nlohmann::json poses = {
      {"detect_seconds", 1.25},
      {"instances", {{"total", gt.size()}, {"visible", 3}}},
      {"hypotheses",
       {{{"rank", 1}, {"score", 10.0}, {"T_world_object", first}, {"correct", true}, {"error_mm", 0.1}},
        {{"rank", 2}, {"score", 5.0}, {"T_world_object", wrong}, {"correct", false}, {"error_mm", 40.0}}}}};
  io::write_json_file(root / "detect" / "poses" / "Zigzag_Scene_1_psdf.json", poses, 1);
  const fs::path html_path = root / "report.html";
  const auto r = run_binfuse(fmt::format("report {} --out {}", root.string(), html_path.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = read_text(html_path);
  EXPECT_NE(html.find("<td>Zigzag/Scene_1</td><td>PSDF (ours)</td><td>2</td><td>1</td><td>3</td><td>1.25</td>"),
            std::string::npos);
  const auto payloads = viewer_payloads(html);
  ASSERT_EQ(payloads.size(), 1u);
  const auto& panels = payloads[0]["panels"];
  ASSERT_EQ(panels.size(), 2u);  // PSDF and the truth
  const auto& p = panels[0]["poses"];
  ASSERT_EQ(p["hypotheses"].size(), 2u);
  EXPECT_EQ(p["hypotheses"][0]["correct"], true);
  EXPECT_EQ(p["hypotheses"][1]["correct"], false);
  EXPECT_EQ(p["hypotheses"][1]["T"][3].get<double>(), first[3].get<double>() + 40.0);
  EXPECT_EQ(panels[0]["poses_summary"], "2 poses, 1 correct (green), 1 wrong (red)");
  // The part's surface samples: about 1500 points on the model (its bounding box holds them).
  const auto pts = decode_array<float>(p["model_points"].get<std::string>());
  EXPECT_GT(pts.size() / 3, 700u);
  EXPECT_LE(pts.size() / 3, 3000u);
  EXPECT_FALSE(panels[1].contains("poses"));
}

TEST_F(CliReport, OpensInHeadlessChromium) {
  const fs::path root = dir_->path();
  const fs::path html_path = root / "browser.html";
  auto r = run_binfuse(fmt::format("report {} --out {}", root.string(), html_path.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  if (r.output.find("3D viewer's script") != std::string::npos)
    GTEST_SKIP() << "the viewer bundle was not built (no web/node_modules: scripts/install-web-deps.sh)";
  const fs::path shot = root / "browser.png";
  const std::string cmd = fmt::format("node {}/web/test/check_report.mjs {} {} 0.02 2>&1", BINFUSE_SOURCE_DIR,
                                      html_path.string(), shot.string());
  const test::CliResult browser = test::run_shell(cmd);
  const std::string& out = browser.output;
  const int code = browser.status;
  if (code == 77 || code == 127) GTEST_SKIP() << "no headless browser here: " << out;
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("PASSED"), std::string::npos) << out;
  EXPECT_GT(fs::file_size(shot), 10000u);
  EXPECT_TRUE(fs::exists(root / "browser_viewer0.png"));
  // Kept for a look after the run: <build>/Testing/report/.
  const fs::path keep = fs::path(BINFUSE_BINARY_PATH).parent_path().parent_path() / "Testing" / "report";
  std::error_code ec;
  fs::create_directories(keep, ec);
  fs::copy_file(shot, keep / "browser.png", fs::copy_options::overwrite_existing, ec);
  fs::copy_file(root / "browser_viewer0.png", keep / "browser_viewer0.png", fs::copy_options::overwrite_existing, ec);
}

TEST(CliReportBadInput, MissingPartsAndNonsense) {
  test::TempDir dir;
  const fs::path root = dir.path();
  // An empty folder: a report that says there is nothing.
  auto r = run_binfuse(fmt::format("report {} --out {}/empty.html", root.string(), root.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(read_text(root / "empty.html").find("no scene found"), std::string::npos);
  // A corrupt per-scene result: named, the rest still comes.
  fs::create_directories(root / "results");
  std::ofstream(root / "results" / "Gear_Scene_1.json") << "{ not json";
  r = run_binfuse(fmt::format("report {} --out {}/corrupt.html", root.string(), root.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Gear_Scene_1.json could not be read"), std::string::npos) << r.output;
  // The docs folder: bench-recon's merged results.json and Google Benchmark JSON files.
  const fs::path docs = root / "docs";
  fs::create_directories(docs / "bench");
  io::write_json_file(docs / "results.json", nlohmann::json::parse(R"({"recon_commit": "abc1234",
      "table1": {"total": {"all": {"psdf": {"mean_distance_mm": 0.4321, "scenes": 3}}}}})"), 1);
  // bench-nbv's section, merged as its --results does.
  report::merge_results_section(docs / "results.json", "nbv", nlohmann::json::parse(R"({
      "curves": {"nbv": {"total": [{"views": 1, "completeness_pct": 40.5, "mean_distance_mm": 0.2, "outlier_pct": 0.1,
                                    "detection_pct": 31.25},
                                   {"views": 4, "completeness_pct": 77.25, "mean_distance_mm": 0.21, "outlier_pct": 0.2,
                                    "detection_pct": 62.5}]},
                 "random": {"total": [{"views": 1, "completeness_pct": 30.0}, {"views": 4, "completeness_pct": 60.0}]},
                 "dome": {"full": [{"views": 1, "completeness_pct": 20.0, "detection_pct": null}]}},
      "all_views": {"total": {"completeness_pct": 95.5, "mean_distance_mm": 0.19, "outlier_pct": 1.0}}})"));
  io::write_json_file(docs / "bench" / "bench_x.json", nlohmann::json::parse(R"({"context": {"date": "2026-12-15",
      "num_cpus": 2}, "benchmarks": [{"name": "BM_Thing/7", "run_type": "iteration", "real_time": 12.5,
      "cpu_time": 11.0, "time_unit": "ms", "iterations": 4}]})"), 1);
  r = run_binfuse(fmt::format("report {} --out {}/docs.html", docs.string(), root.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string dh = read_text(root / "docs.html");
  EXPECT_NE(dh.find("bench-recon at commit abc1234"), std::string::npos);
  EXPECT_NE(dh.find("<td>0.432</td>"), std::string::npos);
  EXPECT_NE(dh.find("Next-best-view (bench-nbv)"), std::string::npos);
  EXPECT_NE(dh.find("completeness (%), all bins"), std::string::npos);
  EXPECT_NE(dh.find("mean distance (mm), all bins"), std::string::npos);
  EXPECT_NE(dh.find("next-best-view"), std::string::npos);
  EXPECT_NE(dh.find("random (mean of seeds)"), std::string::npos);
  EXPECT_NE(dh.find("dome order"), std::string::npos);  // eval::kNbvStrategies' label
  EXPECT_EQ(dh.find("completeness (%), low bins"), std::string::npos);  // no low-bin curves given
  // Detection where the curves have its numbers (all bins), not where they are null (full bins).
  EXPECT_NE(dh.find("detection rate (%), all bins"), std::string::npos);
  EXPECT_NE(dh.find("completeness (%), full bins"), std::string::npos);
  EXPECT_EQ(dh.find("detection rate (%), full bins"), std::string::npos);
  EXPECT_EQ(io::read_json_file(docs / "results.json")["recon_commit"], "abc1234");  // kept by the merge
  EXPECT_NE(dh.find("<td>BM_Thing/7</td><td>12.500</td><td>11.000</td><td>ms</td><td>4</td>"), std::string::npos);
  // Nonsense: no such folder, not .html, too few triangles, a missing viewer script. None of them
  // touches an existing report.
  const std::string good = read_text(root / "empty.html");
  r = run_binfuse(fmt::format("report {}/nope --out {}/empty.html", root.string(), root.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not a folder"), std::string::npos) << r.output;
  r = run_binfuse(fmt::format("report {} --out {}/report.txt", root.string(), root.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  r = run_binfuse(fmt::format("report {} --out {}/empty.html --max-triangles 10", root.string(), root.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--max-triangles"), std::string::npos) << r.output;
  r = run_binfuse(fmt::format("report {} --out {}/empty.html --viewer-js {}/none.js", root.string(), root.string(),
                              root.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--viewer-js"), std::string::npos) << r.output;
  EXPECT_EQ(read_text(root / "empty.html"), good);
}

}  // namespace
}  // namespace binfuse
