// binfuse bench-detect: the paper's Table 2 (SPEC §10.2): detection rates of the PPF detector per
// bin type, part and input on simulated ROBI-like scenes. The inputs, the crop and the protocol are
// eval::detect_scene's, the table eval::make_table2's (src/binfuse/eval/detection_benchmark.h).
// Errors (docs/reliability.md F4): the settings, --out-json and the scenes are checked before
// anything is loaded; a failed run counts as no detection ("FAILED" on stdout, failed_runs in the
// JSON, a warning at the end); when no run took place or every one failed (eval::check_table2_runs)
// the run is an error and --out-json is not written.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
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
  // As detect's --sampling-ratio: a ratio finer than the ICP's default 0.01 takes the ICP's with it.
  c.ppf.model.set_sampling_ratio(c.ppf.model.sampling_ratio);
  require(a.scenes != "test" || !a.fused.empty(), "--scenes test needs --fused", "--scenes",
          "pass --fused <dir> or list the scenes");
  c.validate();
  // Every output path before the scenes are looked at (F14).
  io::check_output_file(a.out_json, "--out-json");
  // An existing cache folder may be read-only (shared, prebuilt models: written only when a model is
  // missing or stale); a missing one, or a file in its place, is checked as an output.
  if (!a.cache_dir.empty() && !std::filesystem::is_directory(a.cache_dir))
    io::check_output_folder(a.cache_dir, "--cache-dir");
  if (!a.poses_dir.empty()) io::check_output_folder(a.poses_dir, "--poses-dir");
  const eval::DetectionBenchmark done = eval::run_detection_benchmark(a.data, a.scenes, c, [](const auto& s) {
    for (const auto& n : s.notes) std::cerr << "note: " << n << "\n";
    for (const auto& r : s.runs)
      std::cout << fmt::format("{} {} {}: {}/{} (visib >= 0.5), {}/{} (>= 0.1), {:.1f} s{}\n", s.scene.id(), s.bin, r.input,
                               r.visib_05.matched, r.visib_05.counted, r.visib_01.matched, r.visib_01.counted, r.seconds,
                               r.failure.empty() ? "" : "  FAILED (counted as no detection)")
                << std::flush;
  });  // --out-json is not written when Table 2 would say nothing (eval::check_table2_runs)
  nlohmann::json table = eval::make_table2(done.scenes, c, {});
  table["run_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();  // results.md
  io::write_json_file(a.out_json, table, 2);
  std::cout << "-> " << a.out_json << "\n";
  if (done.count.failed > 0)
    std::cerr << fmt::format("warning: {} of {} detection runs failed and count as no detection (the notes above, "
                             "failed_runs in {})\n",
                             done.count.failed, done.count.runs, a.out_json);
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
  sub->add_option("--sampling-ratio", a->config.ppf.model.sampling_ratio,
                  "tau_d / d, the model's and the scene's sampling distance over the part's diameter (SPEC §10.1: 0.05)")
      ->capture_default_str();
  sub->add_option("--max-pair-table-mb", a->config.ppf.model.max_pair_table_mb,
                  "refuse to train a part's model whose pair table would need more memory, MB (as detect's)")
      ->capture_default_str();
  sub->add_flag("--no-icp", a->no_icp, "skip the ICP refinement");
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run_bench_detect(*a); });
}, {{"ppf.reference_point_step", "--reference-step"}, {"ppf.model.sampling_ratio", "--sampling-ratio"},
    {"ppf.model.max_pair_table_mb", "--max-pair-table-mb"},
    {"table2", "binfuse bench-detect"}});

}  // namespace
}  // namespace binfuse::cli
