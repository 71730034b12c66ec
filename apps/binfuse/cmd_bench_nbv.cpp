// binfuse bench-nbv: the proof of next-best-view planning (issue 15 item 3, docs/nbv.md): curves of
// completeness, mean distance and outliers against the number of fused views for next-best-view,
// the dome's order, random orders, the farthest-viewpoint heuristic and the truth oracle, per scene
// (kept in the work folder, so a killed run resumes) and pooled per bin type into one JSON, with the
// PPF detection rate of every checkpoint's mesh by bench-detect's protocol (--no-detection: off).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/nbv_benchmark.h"
#include "binfuse/eval/nbv_plots.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/number_list.h"
#include "binfuse/report/results_report.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {
namespace {

struct BenchNbvArgs {
  std::string data, scenes = "all", work = "out/bench-nbv", out_json, checkpoints, results, plots;
  std::string cache_dir = "out/bench-detect/models";  // bench-detect's default: the same trained models
  bool no_detection = false;
  FuseConfig config;
  eval::NbvBenchmarkConfig bench;
};

void run(BenchNbvArgs& a) {
  a.config.method = fusion::FusionMethod::Psdf;
  a.config.validate();
  ThreadLimit threads(a.config.threads);
  a.bench.fusion = a.config;
  if (!a.checkpoints.empty())
    a.bench.checkpoints = io::parse_counts(a.checkpoints, false, "--checkpoints", "give increasing counts such as 1,2,4,8,12");
  a.bench.detection = !a.no_detection;
  a.bench.detector.model_cache_dir = a.cache_dir;
  a.bench.validate();
  // As bench-detect: an existing cache folder may be read-only (written only when a model is
  // missing or stale); a missing one, or a file in its place, is checked as an output.
  if (a.bench.detection && !a.cache_dir.empty() && !std::filesystem::is_directory(a.cache_dir))
    io::check_output_folder(a.cache_dir, "--cache-dir");
  if (!a.plots.empty()) io::check_output_folder(a.plots, "--plots");  // before hours of work
  const auto runs = eval::run_nbv_benchmark(a.data, a.scenes, a.work, a.bench, [](const eval::NbvSceneRun& r) {
    if (r.reused) std::cout << r.id << ": reused " << r.file.string() << "\n";
    else std::cout << fmt::format("{}: {} views, {:.0f} s{} -> {}\n", r.id, r.curves.views, r.curves.seconds,
                                  r.curves.all_views.detection
                                      ? fmt::format(", all views detect {}/{}", r.curves.all_views.detection->matched,
                                                    r.curves.all_views.detection->instances)
                                      : "",
                                  r.file.string())
                   << std::flush;
  });
  std::vector<eval::SceneNbvCurves> done;
  for (const auto& r : runs) done.push_back(r.curves);
  const nlohmann::json j = eval::nbv_results_json(done, a.bench);
  io::write_json_file(a.out_json, j, 1);
  std::cout << "-> " << a.out_json << "\n";
  if (!a.results.empty()) {
    report::merge_results_section(a.results, "nbv", j);
    std::cout << "-> " << a.results << " (nbv)\n";
  }
  if (!a.plots.empty())
    for (const auto& f : eval::write_nbv_plots(a.plots, j, a.out_json)) std::cout << "-> " << f.string() << "\n";
}

const RegisterCommand reg("bench-nbv", [](CLI::App& app) {
  auto a = std::make_shared<BenchNbvArgs>();
  a->config.method = fusion::FusionMethod::Psdf;
  CLI::App* sub = app.add_subcommand("bench-nbv", "next-best-view against dome, random, coverage and oracle view orders");
  sub->add_option("--data", a->data, "ROBI data root (bench-recon's <work>/data)")->required();
  sub->add_option("--scenes", a->scenes, "all, or a list such as Zigzag/Scene_2,Gear/Scene_3")->capture_default_str();
  sub->add_option("--work", a->work, "per-scene results (reused when present)")->capture_default_str();
  sub->add_option("--out-json", a->out_json, "the pooled curves (results.json's nbv section)")->required();
  sub->add_option("--results", a->results, "also store the curves as the nbv section of this results.json (docs/)");
  sub->add_option("--plots", a->plots, "also draw the curves as PNG plots into this folder (docs/img: nbv_<metric>_<bin>.png)");
  sub->add_option("--checkpoints", a->checkpoints, "view counts to evaluate, e.g. 1,2,4,8,12,20,30 (default 1-4,6,8,10,12,15,20,25,30)");
  sub->add_option("--oracle-tolerance-mm", a->bench.oracle_tolerance_mm, "oracle: a sample is measured within this")
      ->capture_default_str();
  sub->add_option("--ray-stride-px", a->bench.utility.ray_stride_px, "nbv: candidate rays every Nth pixel")->capture_default_str();
  sub->add_flag("--no-detection", a->no_detection,
                "skip the PPF detection rate of each checkpoint's mesh (detection_pct null; quicker)");
  sub->add_option("--cache-dir", a->cache_dir, "trained detection models, <part>.ppf (bench-detect's)")
      ->capture_default_str();
  add_fuse_flags(*sub, a->config);
  sub->remove_option(sub->get_option("--views"));
  sub->remove_option(sub->get_option("--method"));
  sub->callback([a] { run(*a); });
}, {kDepthRangeFieldFlags, kTruncationBandFieldFlags});

}  // namespace
}  // namespace binfuse::cli
