// binfuse bench-recon: the paper's reconstruction comparison (SPEC §9, §12; Table 1, Fig. 8) on a
// simulated ROBI-like benchmark; the phases, the work folder and its resume rules are
// bench::run_recon_benchmark's (src/binfuse/bench/recon_benchmark.h).
#include <iostream>
#include <string>
#include <utility>

#include "binfuse/bench/recon_benchmark.h"
#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/number_list.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {
namespace {

struct BenchArgs {
  std::string work = "out/bench-recon", out_dir = "docs", parts = "all", phase = "all", shard = "0/1";
  std::string sweep_kappas, sweep_sigma, sweep_pi;  // empty: the defaults
  bench::ReconBenchmarkConfig bench;
  FuseConfig config;
};

void run(BenchArgs& a) {
  a.config.validate();
  const std::vector<bench::ReconPhase> phases = bench::recon_phases_from_string(a.phase, "--phase");
  std::tie(a.bench.shard_index, a.bench.shard_count) = bench::shard_from_string(a.shard, "--shard");
  a.bench.work_dir = a.work;
  a.bench.out_dir = a.out_dir;
  a.bench.parts = bench::parts_from_string(a.parts, "--parts " + a.parts);
  a.bench.fusion = a.config;
  a.bench.threads = a.config.threads;
  a.bench.fusion_settings = to_json(a.config);
  // A grid given with --no-sweep would be ignored: the train phase does not sweep then.
  for (const auto& [flag, list] : {std::pair{"--sweep-kappas", &a.sweep_kappas},
                                   std::pair{"--sweep-sigma-thresholds-mm", &a.sweep_sigma},
                                   std::pair{"--sweep-inlier-thresholds", &a.sweep_pi}})
    require(a.bench.sweep || list->empty(), "a sweep grid was given with --no-sweep, which does not sweep", flag,
            std::string("drop --no-sweep to sweep this grid, or drop ") + flag + " to use the given kappa and gate");
  if (!a.sweep_kappas.empty())
    a.bench.sweep_kappas = io::parse_numbers(a.sweep_kappas, 0, "--sweep-kappas", "give a list such as 5,10,20,40");
  if (!a.sweep_sigma.empty())
    a.bench.sweep_sigma_thresholds_mm =
        io::parse_numbers(a.sweep_sigma, 0, "--sweep-sigma-thresholds-mm", "give a list in mm such as 0.75,1,1.5,2");
  if (!a.sweep_pi.empty())
    a.bench.sweep_inlier_thresholds =
        io::parse_numbers(a.sweep_pi, 0, "--sweep-inlier-thresholds", "give a list in [0, 1) such as 0.3,0.4,0.5,0.6,0.7");
  a.bench.validate();
  io::check_output_folder(a.work, "--work");  // a file given as --work is named with the flag (F7)
  bench::run_recon_benchmark(a.bench, phases, std::cout, std::cerr);
}

const RegisterCommand reg("bench-recon", [](CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  bench::ReconBenchmarkConfig& b = a->bench;
  CLI::App* sub = app.add_subcommand("bench-recon", "the reconstruction benchmark (Table 1, Fig. 8) on simulated bins");
  sub->add_option("--work", a->work, "working folder (data/, train/, results/, fused/)")->capture_default_str();
  sub->add_option("--out", a->out_dir, "where results.md, results.json and img/ go")->capture_default_str();
  sub->add_option("--phase", a->phase, "all | simulate | train | test | report")->capture_default_str();
  sub->add_option("--parts", a->parts, "all or a list such as Gear,Zigzag")->capture_default_str();
  sub->add_option("--full-bins", b.full_bins, "full bins per part")->capture_default_str();
  sub->add_option("--low-bins", b.low_bins, "low bins per part")->capture_default_str();
  sub->add_option("--train-per-bin", b.train_per_bin, "train scenes per part and bin type")->capture_default_str();
  sub->add_option("--preset", b.preset,
                  "paper: the paper's scale (1280x1024 images, 0.5 mm voxels, 1.5 mm truncation); quick: 0.25-scale "
                  "images, 1.5 mm voxels, 4.5 mm truncation (smoke runs, not the paper's scale); the paper preset "
                  "fuses with the incidence distance, quick with the projective one; --scale, --voxel-mm, "
                  "--truncation-mm and --sdf-distance override either")
      ->check(CLI::IsMember({"paper", "quick"}))
      ->capture_default_str();
  sub->add_option("--scale", b.image_scale, "image scale (1 = full 1280x1024; default from --preset)");
  sub->add_option("--scene-views", b.views_per_scene, "views per scene (0 = the whole dome: 88 full / 42 low)")
      ->capture_default_str();
  sub->add_option("--seed", b.seed, "scene n uses seed + n")->capture_default_str();
  sub->add_option("--jobs", b.jobs, "scenes run at once")->capture_default_str();
  sub->add_option("--shard", a->shard, "test phase: run test scenes k with k % n == i (i/n)")->capture_default_str();
  sub->add_option("--convergence-every", b.convergence_every_views, "convergence point every N views (0 = off)")
      ->capture_default_str();
  sub->add_option("--commit", b.commit, "commit recorded in the report (default: git rev-parse in the cwd)");
  sub->add_flag("!--no-sweep", b.sweep, "train: use the given kappa / gate instead of sweeping");
  sub->add_option("--sweep-kappas", a->sweep_kappas, "train: the kappas swept (default: paper 5,10,20,40, quick 5,10,20)");
  sub->add_option("--sweep-sigma-thresholds-mm", a->sweep_sigma, "train: the sigma_thr swept, mm (default 0.75,1,1.5,2)");
  sub->add_option("--sweep-inlier-thresholds", a->sweep_pi, "train: the pi_thr swept (default: paper 0.3,0.4,0.5,0.6,0.7, quick 0.3,0.5,0.7)");
  sub->add_flag("--keep-cache", b.keep_observation_cache,
                "write and keep per-view observation caches in <work>/cache (default: none is written)");
  add_fuse_flags(*sub, a->config);
  // Every method runs and every view is fused: these two fuse flags do not apply.
  sub->remove_option(sub->get_option("--method"));
  sub->remove_option(sub->get_option("--views"));
  sub->get_option("--sdf-distance")->default_str("from --preset");
  sub->callback([a, sub] {
    // The preset fills what the command line leaves open.
    const bench::ReconPreset preset = bench::recon_preset(a->bench.preset, "--preset");
    if (sub->count("--scale") == 0) a->bench.image_scale = preset.image_scale;
    if (sub->count("--voxel-mm") == 0) a->config.grid.voxel_size_mm = preset.voxel_size_mm;
    if (sub->count("--truncation-mm") == 0) a->config.integration.truncation_mm = preset.truncation_mm;
    if (sub->count("--sdf-distance") == 0) a->config.integration.distance = preset.sdf_distance;
    a->bench.sweep_kappas = preset.sweep_kappas;  // --sweep-kappas / --sweep-inlier-thresholds override (run)
    a->bench.sweep_inlier_thresholds = preset.sweep_inlier_thresholds;
    run(*a);
  });
}, {{"GateSweepConfig", "--sweep-sigma-thresholds-mm x --sweep-inlier-thresholds"}, {"GateSweepConfig::kappas", "--sweep-kappas"}, {"GateSweepConfig::sigma_thresholds_mm", "--sweep-sigma-thresholds-mm"},
      {"GateSweepConfig::inlier_thresholds", "--sweep-inlier-thresholds"},
      {"full_bins / low_bins", "--full-bins / --low-bins"}, {"views_per_scene", "--scene-views"}, {"image_scale", "--scale"},
      kDepthRangeFieldFlags, kTruncationBandFieldFlags});

}  // namespace
}  // namespace binfuse::cli
