// The paper's reconstruction comparison (SPEC §9, §12; Table 1, Fig. 8) on a simulated ROBI-like
// benchmark, in four phases over one work folder (`binfuse bench-recon` is its command line):
//   simulate  7 parts x (F full + L low) bins into <work>/data (a scene already there with the
//             same seed, bin, scale and view count is reused)
//   train     the train split (the first `train_per_bin` scenes of each bin type): an inlier model
//             trained on it (<work>/train/inlier_model.json), the sweep of kappa, sigma_thr and
//             pi_thr (<work>/train/sweep/<scene>.json) and the choice, <work>/train/params.json
//   test      every test scene of this shard fused with every method and evaluated:
//             <work>/results/<Object>_Scene_<n>.json and <work>/fused/<Object>/Scene_<n>/<method>.ply
//   report    merges the per-scene JSON into <out>/results.json (table1, convergence, sweep) and
//             writes <out>/results.md with the plots in <out>/img/; Table 2 from
//             <work>/detect/table2.json (bench-detect) when it is there
// Every phase resumes: a per-scene file is written atomically and last, so a finished scene is
// kept and a killed run never leaves half of one. <work>/bench.json (recon_work_folder.h) keeps
// the configuration; run_recon_benchmark refuses a work folder made with another one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "binfuse/eval/gate_sweep.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/sim/parts.h"

namespace binfuse::bench {

struct ReconBenchmarkConfig {
  std::filesystem::path work_dir = "out/bench-recon";  // data/, train/, results/, fused/, cache/, bench.json
  std::filesystem::path out_dir = "docs";              // results.md, results.json, img/
  std::string preset = "paper";           // recorded in bench.json and the report (recon_preset)
  std::vector<std::string> parts = sim::part_names();  // simulator part names, in scene order
  int full_bins = 3;                      // full bins per part: scenes 1..full_bins
  int low_bins = 2;                       // low bins per part: the scenes after the full ones
  int train_per_bin = 1;                  // train scenes per part and bin type (the first ones)
  int views_per_scene = 0;                // 0 = the whole dome: 88 views (full bin) / 42 (low bin)
  double image_scale = 1.0;               // 1 = the full 1280x1024 images
  uint64_t seed = 7000;                   // scene n is simulated with seed + n
  int jobs = 1;                           // scenes run at once (each is parallel inside as well)
  int shard_index = 0, shard_count = 1;   // test phase: the test scenes k with k % count == index
  size_t convergence_every_views = 8;     // convergence point every N views (0 = off)
  bool sweep = true;                      // train: sweep kappa and the gate; false: use `fusion`'s
  // The train sweep's grid (eval::GateSweepConfig's defaults): kappas, sigma_thr (mm), pi_thr.
  std::vector<double> sweep_kappas = eval::default_sweep_kappas();
  std::vector<double> sweep_sigma_thresholds_mm = eval::default_sweep_sigma_thresholds_mm();
  std::vector<double> sweep_inlier_thresholds = eval::default_sweep_inlier_thresholds();
  bool keep_observation_cache = false;    // write per-view observation caches into <work>/cache
  std::string commit;                     // recorded in the report; empty = `git rev-parse` in the cwd
  int threads = 0;                        // worker threads, 0 = all cores
  fusion::MethodConfig fusion;            // grid, truncation, kappa, gate; `method` is unused (all run)
  nlohmann::json fusion_settings = nlohmann::json::object();  // recorded as the report's settings.fusion

  // Throws binfuse::Error naming the field (full_bins / low_bins, train_per_bin (>= 1 and no more
  // than the bins of each simulated bin type), image_scale (in (0, 1]), jobs, views_per_scene,
  // shard_index / shard_count, parts, the sweep grid (GateSweepConfig::...), or the fusion field).
  void validate() const;
};

// The image scale, voxel size, truncation, signed distance and train sweep grid of a preset: "paper"
// (1280x1024 images, 0.5 mm voxels, 1.5 mm truncation: the paper's scale; the incidence-scaled
// distance, kept on the paper-scale train split for issue 13 item 5 (docs/evaluation.md); kappa 5,
// 10, 20, 40 x pi_thr 0.3 to 0.7 by 0.1, the grid docs/results.md was chosen on) or "quick"
// (0.25-scale images, 1.5 mm voxels, 4.5 mm truncation, the projective distance, the sweep's
// default grid: smoke runs and tests). sigma_thr is the default grid's for both. Error naming
// `where` for another name.
struct ReconPreset {
  double image_scale = 1.0;
  double voxel_size_mm = 0.5;
  double truncation_mm = 1.5;
  fusion::SdfDistance sdf_distance = fusion::SdfDistance::incidence;
  std::vector<double> sweep_kappas = eval::default_sweep_kappas();
  std::vector<double> sweep_inlier_thresholds = eval::default_sweep_inlier_thresholds();
};
ReconPreset recon_preset(const std::string& name, const std::string& where);

// "all" (sim::part_names()) or a comma-separated list of part names; Error naming `where` for an
// unknown part.
std::vector<std::string> parts_from_string(const std::string& spec, const std::string& where);

// "i/n" with 0 <= i < n: {i, n}; Error naming `where` otherwise.
std::pair<int, int> shard_from_string(const std::string& text, const std::string& where);

enum class ReconPhase { simulate, train, test, report };
std::string to_string(ReconPhase phase);
// "all" (the four in order) or one phase name; Error naming `where` otherwise.
std::vector<ReconPhase> recon_phases_from_string(const std::string& name, const std::string& where);

// One scene of the benchmark: scenes 1..F of a part are full bins, F+1..F+L low bins; of each bin
// type the first train_per_bin are the train split.
struct BenchmarkScene {
  std::string part;
  int number = 0;
  std::string bin;  // "full" | "low"
  bool train = false;
  std::filesystem::path dir(const std::filesystem::path& data_dir) const;  // <data>/<part>/Scene_<n>
  std::string id() const;                                                  // <part>_Scene_<n>
};
std::vector<BenchmarkScene> benchmark_scenes(const ReconBenchmarkConfig& config);

// The phases. Each writes one line per finished scene to `log`; each assumes a checked work folder
// (check_work_folder, which run_recon_benchmark calls) and throws binfuse::Error listing every
// scene that failed after running the others.
void simulate_benchmark(const ReconBenchmarkConfig& config, std::ostream& log);
void train_benchmark(const ReconBenchmarkConfig& config, std::ostream& log);
void test_benchmark(const ReconBenchmarkConfig& config, std::ostream& log);
// Returns the test scenes that have no results yet (left out of the report).
std::vector<std::string> report_benchmark(const ReconBenchmarkConfig& config);

// Validates the config, checks (or records) the work folder's configuration, then runs `phases`
// in the order given, each framed by "== bench-recon: <phase>" and "== <phase> done in ... s" on
// `log`; the report's missing scenes are a warning on `warnings`.
void run_recon_benchmark(const ReconBenchmarkConfig& config, const std::vector<ReconPhase>& phases,
                         std::ostream& log, std::ostream& warnings);

}  // namespace binfuse::bench
