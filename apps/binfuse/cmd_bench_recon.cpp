// binfuse bench-recon: the paper's reconstruction comparison (SPEC §9, §12; Table 1, Fig. 8) on a
// simulated ROBI-like benchmark. Phases (each can run on its own; `all` runs them in order):
// Presets: `paper` (default: 1280x1024 images, 0.5 mm voxels, 1.5 mm truncation, the paper's
// scale) and `quick` (0.25-scale images, 1.5 mm voxels, 4.5 mm truncation: smoke runs and tests).
// <work>/bench.json records the configuration; a run with another one is refused. Every phase
// resumes: finished scenes (atomically written per-scene files) are kept.
//   simulate  7 parts x (F full + L low) bins into <work>/data (reused when already there with
//             the same settings)
//   train     the train split (the first `--train-per-bin` scenes of each bin type): an inlier
//             model trained on it, and the sweep of kappa, sigma_thr and pi_thr; writes
//             <work>/train/params.json
//   test      every test scene of this shard (--shard i/n) fused with every method and evaluated:
//             <work>/results/<Object>_Scene_<n>.json and <work>/fused/<Object>/Scene_<n>/<method>.ply
//   report    merges the per-scene JSON into <out>/results.json (table1, convergence, sweep) and
//             writes <out>/results.md with the plots in <out>/img/; Table 2 from
//             <work>/detect/table2.json (binfuse bench-detect --out-json) when it is there
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/gate_sweep.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/eval/table1.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/stereo/inlier_model.h"
#include "binfuse/stereo/inlier_training.h"
#include "binfuse/io/json_util.h"
#include "binfuse/report/recon_table.h"
#include "binfuse/report/results_report.h"
#include "binfuse/sim/generator.h"
#include "binfuse/sim/parts.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {
namespace {

struct BenchArgs {
  std::string work = "out/bench-recon";
  std::string out_dir = "docs";
  std::string parts = "all";
  std::string phase = "all";
  std::string shard = "0/1";
  std::string commit;
  std::string preset = "paper";
  int full_bins = 3, low_bins = 2, train_per_bin = 1, views = 0, jobs = 1;
  double scale = 1.0;
  uint64_t seed = 7000;
  size_t convergence_every = 8;
  bool sweep = true, keep_cache = false;
  FuseConfig config;
};

struct SceneRef {
  std::string part;
  int number = 0;
  std::string bin;
  bool train = false;
  std::filesystem::path dir(const std::filesystem::path& data) const {
    return data / part / ("Scene_" + std::to_string(number));
  }
  std::string id() const { return part + "_Scene_" + std::to_string(number); }
};

std::vector<std::string> chosen_parts(const std::string& spec) {
  if (spec == "all") return sim::part_names();
  std::vector<std::string> out;
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, ',');) {
    const auto names = sim::part_names();
    require(std::find(names.begin(), names.end(), p) != names.end(), "unknown part '" + p + "'", "--parts " + spec,
            "use all or a comma-separated list of " + fmt::format("{}", fmt::join(names, ",")));
    out.push_back(p);
  }
  return out;
}

// Scenes 1..F are full bins, F+1..F+L low bins; of each bin type the first train_per_bin are train.
std::vector<SceneRef> benchmark_scenes(const BenchArgs& a) {
  std::vector<SceneRef> out;
  for (const auto& part : chosen_parts(a.parts)) {
    for (int k = 0; k < a.full_bins; ++k) out.push_back({part, 1 + k, "full", k < a.train_per_bin});
    for (int k = 0; k < a.low_bins; ++k) out.push_back({part, 1 + a.full_bins + k, "low", k < a.train_per_bin});
  }
  return out;
}

std::pair<int, int> parse_shard(const std::string& s) {
  int i = -1, n = 0;
  char slash = 0;
  std::stringstream ss(s);
  ss >> i >> slash >> n;
  require(!ss.fail() && slash == '/' && n >= 1 && i >= 0 && i < n && ss.peek() == EOF,
          "'" + s + "' is not a shard i/n with 0 <= i < n", "--shard", "use e.g. 0/4 ... 3/4, or 0/1 for all");
  return {i, n};
}

// Runs fn over the items with `jobs` worker threads (each scene is parallel inside as well);
// returns the errors (one line per failed item) instead of stopping at the first.
template <typename Item, typename Fn>
std::vector<std::string> run_jobs(const std::vector<Item>& items, int jobs, Fn fn) {
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::vector<std::string> errors;
  auto worker = [&] {
    for (size_t i = next++; i < items.size(); i = next++) {
      try {
        fn(items[i]);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        errors.push_back(items[i].id() + ": " + e.what());
        spdlog::error("{}: {}", items[i].id(), e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < std::max(1, jobs); ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return errors;
}

void fail_on(const std::vector<std::string>& errors, const std::string& phase) {
  if (errors.empty()) return;
  throw Error(fmt::format("{} of the scenes failed in phase {}: {}", errors.size(), phase, fmt::join(errors, "; ")),
              "bench-recon", "fix the cause and rerun the phase (finished scenes are kept)");
}

// ---- the work folder's configuration ----
// Everything that makes results of two runs incomparable. A work folder keeps one configuration:
// resuming it with another would silently mix scales, voxel sizes or parts in one table.
nlohmann::json work_configuration(const BenchArgs& a) {
  return {{"preset", a.preset},
          {"scale", a.scale},
          {"voxel_size_mm", a.config.grid.voxel_size_mm},
          {"truncation_mm", a.config.integration.truncation_mm},
          {"sdf_distance", fusion::to_string(a.config.integration.distance)},
          {"parts", chosen_parts(a.parts)},
          {"full_bins", a.full_bins},
          {"low_bins", a.low_bins},
          {"train_per_bin", a.train_per_bin},
          {"views", a.views},
          {"seed", a.seed}};
}

void check_work_configuration(const BenchArgs& a) {
  const std::filesystem::path path = std::filesystem::path(a.work) / "bench.json";
  const nlohmann::json mine = work_configuration(a);
  if (!std::filesystem::exists(path)) {
    std::filesystem::create_directories(a.work);
    io::write_json_file(path, mine, 2);
    return;
  }
  const nlohmann::json theirs = io::read_json_file(path);
  std::vector<std::string> differ;
  for (const auto& [key, value] : mine.items())
    if (key != "preset" && (!theirs.contains(key) || theirs[key] != value))
      differ.push_back(fmt::format("{} {} (this run: {})", key, theirs.contains(key) ? theirs[key].dump() : "unset",
                                   value.dump()));
  require(differ.empty(),
          "the work folder was made with another configuration: " + fmt::format("{}", fmt::join(differ, ", ")),
          path.string(), "use another --work folder for this configuration, or delete " + a.work + " to start over");
}

// ---- simulate ----
bool scene_matches(const std::filesystem::path& dir, const BenchArgs& a, uint64_t seed, const std::string& bin) {
  if (!io::looks_like_robi_scene(dir) || !std::filesystem::exists(dir / "Sim" / "scene.json")) return false;
  const nlohmann::json s = io::read_json_file(dir / "Sim" / "scene.json");
  const size_t expected_views = a.views > 0 ? static_cast<size_t>(a.views) : (bin == "full" ? 88u : 42u);
  return s.value("seed", uint64_t{0}) == seed && s.value("bin", std::string()) == bin &&
         s.value("scale", 0.0) == a.scale && s.value("views", nlohmann::json::array()).size() == expected_views;
}

void phase_simulate(const BenchArgs& a, const std::vector<SceneRef>& scenes) {
  const std::filesystem::path data = std::filesystem::path(a.work) / "data";
  size_t reused = 0;
  for (const auto& s : scenes) {
    const uint64_t seed = a.seed + static_cast<uint64_t>(s.number);
    if (scene_matches(s.dir(data), a, seed, s.bin)) {
      ++reused;
      continue;
    }
    sim::SimulationConfig c;
    c.out_dir = data;
    c.object = s.part;
    c.bin = s.bin;
    c.first_scene = s.number;
    c.scenes = 1;
    c.views = a.views;
    c.scale = a.scale;
    c.seed = seed;
    c.overwrite = true;
    const auto t0 = std::chrono::steady_clock::now();
    const auto summary = sim::simulate(c);
    std::cout << fmt::format("simulated {} ({} bin, {} views, {} parts{}) in {:.1f} s\n", s.id(), s.bin,
                             summary.front().views, summary.front().objects,
                             summary.front().at_rest ? "" : ", pile not fully at rest",
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())
              << std::flush;  // a long phase: the log shows each scene as it is done
  }
  if (reused > 0) std::cout << reused << " scenes reused from " << data.string() << "\n";
}

// Ground-truth samples at half the voxel size (SPEC §9: 0.25 mm for the paper's 0.5 mm voxels),
// so that the outlier % per truth sample means the same at every scale.
eval::TruthConfig truth_config(const BenchArgs& a) {
  eval::TruthConfig t;
  t.sample_spacing_mm = a.config.grid.voxel_size_mm / 2.0;
  return t;
}

// ---- train ----
void phase_train(const BenchArgs& a, const std::vector<SceneRef>& scenes) {
  const std::filesystem::path work(a.work), data = work / "data", train_dir = work / "train";
  std::filesystem::create_directories(train_dir);
  std::vector<SceneRef> train;
  for (const auto& s : scenes)
    if (s.train) train.push_back(s);
  require(!train.empty(), "the train split is empty", "--train-per-bin", "use 1 or more");
  for (const auto& s : train)
    require(io::looks_like_robi_scene(s.dir(data)), "train scene " + s.id() + " is missing", s.dir(data).string(),
            "run the simulate phase first");

  // 1. The inlier model of the train split (stereo::train_inlier_model, the defaults of
  //    train-inlier-model); kept when a killed run already wrote it (saved atomically, so it is whole).
  const std::filesystem::path model = train_dir / "inlier_model.json";
  if (!std::filesystem::exists(model)) {
    stereo::InlierTrainingConfig training;
    for (const auto& s : train) training.inputs.push_back(s.dir(data));
    std::cout << "training the inlier model on " << train.size() << " scenes\n" << std::flush;
    const stereo::InlierTraining trained = stereo::train_inlier_model(training);
    trained.model.save(model);
    std::cout << fmt::format("{} views, {} labelled pixels, inlier prior {:.4f} -> {}\n", trained.views,
                             trained.labelled_pixels, trained.model.prior_inlier(), model.string());
  }

  // 2. The sweep (eval::sweep_scene): per-scene metrics go to train/sweep/<scene>.json, so a
  //    killed run resumes at the next scene.
  eval::GateSweepConfig sweep;
  sweep.fusion = a.config;
  sweep.fusion.inlier_model = model.string();
  sweep.truth = truth_config(a);
  if (!a.sweep) {
    sweep.kappas = {a.config.psdf.kappa};
    sweep.sigma_thresholds_mm = {a.config.sigma_threshold_mm};
    sweep.inlier_thresholds = {a.config.inlier_threshold};
  }
  const std::filesystem::path sweep_dir = train_dir / "sweep";
  std::filesystem::create_directories(sweep_dir);
  const auto errors = run_jobs(train, a.jobs, [&](const SceneRef& s) {
    const std::filesystem::path done = sweep_dir / (s.id() + ".json");
    if (std::filesystem::exists(done) && io::read_json_file(done).contains("reference_tsdf")) return;
    const eval::SceneSweep r = eval::sweep_scene(io::read_robi_scene(s.dir(data)), s.id(), sweep);
    io::write_json_file(done, r.to_json(), 2);
    std::cout << fmt::format("swept {} in {:.1f} s (observations {:.1f} s, integration into {} volumes {:.1f} s, "
                             "{} gates meshed and evaluated {:.1f} s)\n",
                             s.id(), r.seconds, r.observation_seconds, sweep.kappas.size() + 1, r.integrate_seconds,
                             r.points.size() + 2, r.gates_seconds)
              << std::flush;
  });
  fail_on(errors, "train");

  // 3. The choice on the pooled train metrics (eval::choose_gate).
  std::vector<eval::SceneSweep> swept;
  for (const auto& s : train) swept.push_back(eval::SceneSweep::from_json(io::read_json_file(sweep_dir / (s.id() + ".json"))));
  const eval::GateChoice choice = eval::choose_gate(swept);
  nlohmann::json params = choice.to_json();
  params["inlier_model"] = std::filesystem::absolute(model).string();
  params["train_scenes"] = nlohmann::json::array();
  for (const auto& s : train) params["train_scenes"].push_back(s.id());
  io::write_json_file(train_dir / "params.json", params, 2);
  std::cout << fmt::format("chosen on the train split: kappa {}, sigma_thr {} mm, pi_thr {} -> {}\n",
                           choice.gate.kappa, choice.gate.sigma_threshold_mm, choice.gate.inlier_threshold,
                           (train_dir / "params.json").string());
}

// ---- test ----
void phase_test(const BenchArgs& a, const std::vector<SceneRef>& scenes) {
  const std::filesystem::path work(a.work), data = work / "data";
  const auto params_path = work / "train" / "params.json";
  require(std::filesystem::exists(params_path), "the train phase has not run", params_path.string(),
          "run binfuse bench-recon --phase train first (or --phase all)");
  const nlohmann::json params = io::read_json_file(params_path);
  fusion::MethodConfig config = a.config;
  config.psdf.kappa = params["kappa"].get<double>();
  config.sigma_threshold_mm = params["sigma_threshold_mm"].get<double>();
  config.inlier_threshold = params["inlier_threshold"].get<double>();
  config.inlier_model = params["inlier_model"].get<std::string>();
  const auto [shard, shards] = parse_shard(a.shard);
  std::vector<SceneRef> mine;
  size_t index = 0;
  for (const auto& s : scenes)
    if (!s.train && index++ % static_cast<size_t>(shards) == static_cast<size_t>(shard)) mine.push_back(s);
  std::filesystem::create_directories(work / "results");
  size_t kept = 0;
  for (const auto& s : mine) kept += std::filesystem::exists(work / "results" / (s.id() + ".json")) ? 1u : 0u;
  if (kept > 0) std::cout << kept << " test scenes already evaluated (kept; delete their results/*.json to redo)\n";
  const auto errors = run_jobs(mine, a.jobs, [&](const SceneRef& s) {
    // The per-scene JSON is written last and atomically, after the meshes: when it exists the
    // scene is complete, and a killed run never leaves a half-written one.
    if (std::filesystem::exists(work / "results" / (s.id() + ".json"))) return;
    const io::RobiScene scene = io::read_robi_scene(s.dir(data));
    eval::SceneEvaluationConfig c;
    c.methods = fusion::all_fusion_methods();
    c.fusion = config;
    c.convergence_every = a.convergence_every;
    c.truth = truth_config(a);
    c.mesh_dir = work / "fused" / s.part / ("Scene_" + std::to_string(s.number));
    // The observation cache only pays when a scene is fused again (--keep-cache); writing it costs
    // about 0.4 s per full-resolution view, so by default none is written.
    if (a.keep_cache) c.observation_cache = work / "cache" / s.id();
    std::filesystem::create_directories(c.mesh_dir);
    const auto t0 = std::chrono::steady_clock::now();
    const eval::SceneEvaluation e = eval::evaluate_scene(scene, c);
    nlohmann::json j = e.to_json();
    j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    io::write_json_file(work / "results" / (s.id() + ".json"), j, 2);
    std::cout << report::format_scene_table(e) << std::flush;
  });
  fail_on(errors, "test");
}

// ---- report ----
void phase_report(const BenchArgs& a, const std::vector<SceneRef>& scenes) {
  const std::filesystem::path work(a.work);
  std::vector<nlohmann::json> results;
  std::vector<std::string> missing;
  for (const auto& s : scenes) {
    if (s.train) continue;
    const auto path = work / "results" / (s.id() + ".json");
    if (std::filesystem::exists(path))
      results.push_back(io::read_json_file(path));
    else
      missing.push_back(s.id());
  }
  require(!results.empty(), "no per-scene results to merge", (work / "results").string(),
          "run the test phase first (all shards)");
  const auto params_path = work / "train" / "params.json";
  report::ReconReport report;
  report.table1 = eval::make_table1(results);
  report.convergence = eval::make_convergence_table(results);
  report.train = std::filesystem::exists(params_path) ? io::read_json_file(params_path) : nlohmann::json::object();
  report.scenes = results;
  report.missing = missing;
  report.settings = {{"preset", a.preset},
                     {"scale", a.scale},
                     {"full_bins", a.full_bins},
                     {"low_bins", a.low_bins},
                     {"train_per_bin", a.train_per_bin},
                     {"views", a.views > 0 ? nlohmann::json(a.views) : nlohmann::json("all (88 full / 42 low)")},
                     {"seed", a.seed},
                     {"parts", chosen_parts(a.parts)},
                     {"convergence_every", a.convergence_every},
                     {"truth_sample_spacing_mm", truth_config(a).sample_spacing_mm},
                     {"fusion", to_json(a.config)}};
  report.commit = a.commit.empty() ? report::current_commit() : a.commit;
  // Table 2 (bench-detect on the same data and fused meshes), when it has been run.
  const auto table2 = work / "detect" / "table2.json";
  if (std::filesystem::exists(table2)) report.detection = io::read_json_file(table2);
  report::write_recon_report(a.out_dir, report);
  if (!missing.empty())
    std::cerr << "warning: " << missing.size() << " test scenes have no results yet: " << fmt::format("{}", fmt::join(missing, ", "))
              << "\n";
}

void run(BenchArgs& a) {
  a.config.validate();
  require(a.full_bins >= 0 && a.low_bins >= 0 && a.full_bins + a.low_bins >= 1, "no bins to simulate",
          "--full-bins / --low-bins", "use e.g. 3 and 2");
  require(a.train_per_bin >= 1, "the train split needs at least one scene per bin type", "--train-per-bin", "use 1");
  require(a.jobs >= 1, "--jobs must be at least 1", "--jobs", "use 1 or the number of scenes to run at once");
  require(a.views >= 0, "--views must be >= 0 (0 = the whole dome)", "--views", "use 0");
  const std::vector<std::string> phases = {"simulate", "train", "test", "report"};
  require(a.phase == "all" || std::find(phases.begin(), phases.end(), a.phase) != phases.end(),
          "unknown phase '" + a.phase + "'", "--phase", "use all, simulate, train, test or report");
  parse_shard(a.shard);
  check_work_configuration(a);
  ThreadLimit threads(a.config.threads);
  const std::vector<SceneRef> scenes = benchmark_scenes(a);
  const auto t0 = std::chrono::steady_clock::now();
  auto phase = [&](const std::string& name, auto fn) {
    if (a.phase != "all" && a.phase != name) return;
    const auto t = std::chrono::steady_clock::now();
    std::cout << "== bench-recon: " << name << "\n" << std::flush;
    fn(a, scenes);
    std::cout << fmt::format("== {} done in {:.1f} s\n", name,
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
  };
  phase("simulate", phase_simulate);
  phase("train", phase_train);
  phase("test", phase_test);
  phase("report", phase_report);
  std::cout << fmt::format("bench-recon: {:.1f} s in all\n",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

const RegisterCommand reg("bench-recon", [](CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* sub = app.add_subcommand("bench-recon", "the reconstruction benchmark (Table 1, Fig. 8) on simulated bins");
  sub->add_option("--work", a->work, "working folder (data/, train/, results/, fused/)")->capture_default_str();
  sub->add_option("--out", a->out_dir, "where results.md, results.json and img/ go")->capture_default_str();
  sub->add_option("--phase", a->phase, "all | simulate | train | test | report")->capture_default_str();
  sub->add_option("--parts", a->parts, "all or a list such as Gear,Zigzag")->capture_default_str();
  sub->add_option("--full-bins", a->full_bins, "full bins per part")->capture_default_str();
  sub->add_option("--low-bins", a->low_bins, "low bins per part")->capture_default_str();
  sub->add_option("--train-per-bin", a->train_per_bin, "train scenes per part and bin type")->capture_default_str();
  sub->add_option("--preset", a->preset,
                  "paper: the paper's scale (1280x1024 images, 0.5 mm voxels, 1.5 mm truncation); quick: 0.25-scale "
                  "images, 1.5 mm voxels, 4.5 mm truncation (smoke runs, not the paper's scale); --scale, --voxel-mm "
                  "and --truncation-mm override either")
      ->check(CLI::IsMember({"paper", "quick"}))
      ->capture_default_str();
  sub->add_option("--scale", a->scale, "image scale (1 = full 1280x1024; default from --preset)");
  sub->add_option("--scene-views", a->views, "views per scene (0 = the whole dome: 88 full / 42 low)")
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "scene n uses seed + n")->capture_default_str();
  sub->add_option("--jobs", a->jobs, "scenes run at once")->capture_default_str();
  sub->add_option("--shard", a->shard, "test phase: run test scenes k with k % n == i (i/n)")->capture_default_str();
  sub->add_option("--convergence-every", a->convergence_every, "convergence point every N views (0 = off)")
      ->capture_default_str();
  sub->add_option("--commit", a->commit, "commit recorded in the report (default: git rev-parse in the cwd)");
  sub->add_flag("!--no-sweep", a->sweep, "train: use the given kappa / gate instead of sweeping");
  sub->add_flag("--keep-cache", a->keep_cache, "write and keep per-view observation caches in <work>/cache (default: none is written)");
  add_fuse_flags(*sub, a->config);
  // Every method runs and every view is fused: these two fuse flags do not apply.
  sub->remove_option(sub->get_option("--method"));
  sub->remove_option(sub->get_option("--views"));
  sub->callback([a, sub] {
    // The preset fills what the command line leaves open.
    const bool quick = a->preset == "quick";
    if (sub->count("--scale") == 0) a->scale = quick ? 0.25 : 1.0;
    // At 0.25 scale a pixel covers about 1.7 mm at 450 mm; at full scale 0.43 mm (the paper's
    // 0.5 mm voxels, truncation 3 voxels).
    if (sub->count("--voxel-mm") == 0) a->config.grid.voxel_size_mm = quick ? 1.5 : 0.5;
    if (sub->count("--truncation-mm") == 0) a->config.integration.truncation_mm = quick ? 4.5 : 1.5;
    run(*a);
  });
});

}  // namespace
}  // namespace binfuse::cli
