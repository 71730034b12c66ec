// binfuse bench-detect: the paper's Table 2 (SPEC §10.2; the protocol is eval::detect_scene and
// eval::make_table2): detection rates of the PPF detector per bin type, part and input on simulated
// ROBI-like scenes. Inputs per scene <Object>/Scene_<n>:
//   single-view  the top-centre view's raw depth, back-projected
//   tsdf, tsdf-wthr, psdf   <fused>/<Object>/Scene_<n>/<method>.ply (written by bench-recon)
//   gt-mesh      the true part meshes at their GT poses plus the bin (Sim/bin.stl), sampled at
//                tau_d / 4, the samples facing the top-centre camera
// Every input is cropped to the bin interior (walls and floor cut by --floor-margin-mm, as a cell
// that knows its bin's pose does) and its normals are estimated the same way (PCA on the tau_d
// cloud, oriented to the top-centre camera). Writes table2[bin][part][input] in percent, and with
// --poses-dir every run's hypotheses in detect's schema, labelled against the scene's ground truth.
// Errors (docs/reliability.md F4): the settings (--inputs, --floor-margin-mm, --reference-step),
// --out-json and every scene listed in --scenes are checked before anything is loaded. A run whose
// detector fails on its input (e.g. no point inside the crop box) counts as no detection, as a
// detector that finds nothing would; it is marked "FAILED" on stdout, listed in the notes, counted
// in failed_runs[bin][part][input] of the JSON, and the run ends with a warning. When no run took
// place (every scene or input skipped) or every run failed, the table would say nothing (or 0 %
// throughout): that is an error, exit status 2, and --out-json is not written.
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <map>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/detection_benchmark.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct BenchDetectArgs {
  std::string data, fused, scenes = "test", out_json, cache_dir = "out/bench-detect/models", inputs = "all";
  std::string poses_dir;  // empty: no per-run pose files
  int threads = 0;
  bool no_icp = false;
  eval::DetectionBenchmarkConfig config;
};

void run_bench_detect(BenchDetectArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  require(!a.out_json.empty(), "no output file", "--out-json", "pass --out-json results.json");
  ThreadLimit threads(a.threads);
  eval::DetectionBenchmarkConfig& c = a.config;
  if (a.inputs != "all") {
    c.inputs.clear();
    std::stringstream ss(a.inputs);
    for (std::string item; std::getline(ss, item, ',');) c.inputs.push_back(item);
  }
  c.fused = a.fused;
  c.model_cache_dir = a.cache_dir;
  c.poses_dir = a.poses_dir;
  c.icp = !a.no_icp;
  require(a.scenes != "test" || !a.fused.empty(), "--scenes test needs --fused", "--scenes",
          "pass --fused <dir> or list the scenes");
  std::vector<eval::SceneRef> scenes;
  try {
    c.validate();
    scenes = eval::detection_scenes(a.data, a.fused, a.scenes);
  } catch (const Error& e) {
    // The library names its fields; the command line names the flags.
    static const std::map<std::string, std::string> flags = {
        {"DetectionBenchmarkConfig::inputs", "--inputs"},
        {"DetectionBenchmarkConfig::floor_margin_mm", "--floor-margin-mm"},
        {"DetectionBenchmarkConfig::ppf.reference_point_step", "--reference-step"},
        {"scenes", "--scenes"}};
    if (const auto it = flags.find(e.where()); it != flags.end()) throw Error(e.problem(), it->second, e.fix());
    throw;
  }
  io::check_output_file(a.out_json, "--out-json");
  std::map<std::string, eval::LoadedModel> models;
  std::vector<eval::SceneDetection> done;
  size_t runs = 0, failed = 0;
  std::string first_failure;
  for (const eval::SceneRef& s : scenes) {
    done.push_back(eval::detect_scene(a.data, s, c, models));
    for (const auto& n : done.back().notes) std::cerr << "note: " << n << "\n";
    for (const auto& r : done.back().runs) {
      ++runs;
      if (!r.failure.empty() && failed++ == 0) first_failure = s.id() + " " + r.input + ": " + r.failure;
      std::cout << fmt::format("{} {} {}: {}/{} (visib >= 0.5), {}/{} (>= 0.1), {:.1f} s{}\n", s.id(), done.back().bin,
                               r.input, r.visib_05.matched, r.visib_05.counted, r.visib_01.matched,
                               r.visib_01.counted, r.seconds, r.failure.empty() ? "" : "  FAILED (counted as no detection)")
                << std::flush;
    }
  }
  require(runs > 0, "no detection ran: every scene or input was skipped (see the notes above)", "--scenes " + a.scenes,
          "give scenes simulated by binfuse simulate (with Sim/ ground truth) and, for tsdf / tsdf-wthr / psdf, "
          "--fused with bench-recon's meshes");
  require(failed < runs,
          fmt::format("every detection run failed ({} of {}), so Table 2 would be 0 % throughout; the first: {}", failed,
                      runs, first_failure),
          "binfuse bench-detect", "fix the cause named above (the notes list every run); --out-json was not written");
  nlohmann::json table = eval::make_table2(done, c, {});
  table["run_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();  // results.md
  io::write_json_file(a.out_json, table, 2);
  std::cout << "-> " << a.out_json << "\n";
  if (failed > 0)
    std::cerr << fmt::format("warning: {} of {} detection runs failed and count as no detection (the notes above, "
                             "failed_runs in {})\n",
                             failed, runs, a.out_json);
}

const RegisterCommand reg("bench-detect", [](CLI::App& app) {
  auto a = std::make_shared<BenchDetectArgs>();
  CLI::App* sub = app.add_subcommand("bench-detect", "Table 2: PPF detection rates per bin, part and input (SPEC §10.2)");
  sub->add_option("--data", a->data, "dataset root (<root>/<Object>/Scene_<n> with Sim/)")->required();
  sub->add_option("--fused", a->fused, "bench-recon's fused meshes: <fused>/<Object>/Scene_<n>/<method>.ply");
  sub->add_option("--scenes", a->scenes, "test (the scenes under --fused), all, or Gear/Scene_2,...")->capture_default_str();
  sub->add_option("--inputs", a->inputs, "all or a list of single-view,tsdf,tsdf-wthr,psdf,gt-mesh")->capture_default_str();
  sub->add_option("--out-json", a->out_json, "output JSON (table2[bin][part][input])")->required();
  sub->add_option("--cache-dir", a->cache_dir, "trained models, <part>.ppf")->capture_default_str();
  sub->add_option("--poses-dir", a->poses_dir,
                  "write every run's top-k hypotheses as <dir>/<Object>_Scene_<n>_<input>.json (detect's schema, "
                  "with correct / error_mm / gt_instance and truth_poses; default: none)");
  sub->add_option("--floor-margin-mm", a->config.floor_margin_mm, "crop: cut this much off the bin floor and walls")
      ->capture_default_str();
  sub->add_option("--reference-step", a->config.ppf.reference_point_step, "every N-th scene point is a reference point")
      ->capture_default_str();
  sub->add_flag("--no-icp", a->no_icp, "skip the ICP refinement");
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run_bench_detect(*a); });
});

}  // namespace
}  // namespace binfuse::cli
