// The four phases of the reconstruction benchmark (recon_benchmark.h).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "binfuse/bench/recon_benchmark.h"
#include "binfuse/core/error.h"
#include "binfuse/eval/gate_sweep.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/eval/table1.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/io/sim_scene_file.h"
#include "binfuse/io/task_claim.h"
#include "binfuse/report/recon_table.h"
#include "binfuse/report/results_report.h"
#include "binfuse/sim/generator.h"
#include "binfuse/sim/parts.h"
#include "binfuse/sim/sim_writer.h"
#include "binfuse/stereo/inlier_training.h"

namespace binfuse::bench {
namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Runs fn over the scenes with `jobs` worker threads (each scene is parallel inside as well);
// returns the errors (one line per failed scene) instead of stopping at the first.
template <typename Fn>
std::vector<std::string> run_jobs(const std::vector<BenchmarkScene>& items, int jobs, Fn fn) {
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

// Runs fn on the scenes for which done(scene) is false, each under the claim "<phase>-<scene id>" in
// <work>/claims (io::TaskClaim; issue 16 item 4). A scene that another process holds is left to it;
// once this process has run what it could, it waits for those scenes and runs any whose holder
// stopped without finishing it (killed, or failed). So two processes on one work folder, shards or
// the same run started twice, share the scenes and never write one scene at the same time.
template <typename Done, typename Fn>
std::vector<std::string> run_claimed(const ReconBenchmarkConfig& c, const std::string& phase,
                                     const std::vector<BenchmarkScene>& items, Done done, Fn fn, std::ostream& log) {
  const fs::path claims = c.work_dir / "claims";
  std::vector<BenchmarkScene> pending;
  for (const auto& s : items)
    if (!done(s)) pending.push_back(s);
  std::vector<std::string> errors;
  bool told = false;
  while (!pending.empty()) {
    std::mutex mutex;
    std::vector<size_t> held;
    const auto failed = run_jobs(pending, c.jobs, [&](const BenchmarkScene& s) {
      const auto claim = io::TaskClaim::try_claim(claims, phase + "-" + s.id());
      if (!claim) {
        std::lock_guard<std::mutex> lock(mutex);
        held.push_back(static_cast<size_t>(&s - pending.data()));
        return;
      }
      if (!done(s)) fn(s);
    });
    errors.insert(errors.end(), failed.begin(), failed.end());
    if (held.empty()) break;
    std::sort(held.begin(), held.end());
    if (!told) {
      const std::string who = io::claim_holder(claims, phase + "-" + pending[held.front()].id());
      log << fmt::format("{}: waiting for {} scenes that another process is running ({}{})\n", phase, held.size(),
                         pending[held.front()].id(), who.empty() ? "" : " by " + who)
          << std::flush;
      told = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::vector<BenchmarkScene> next;
    for (size_t i : held)
      if (!done(pending[i])) next.push_back(pending[i]);
    pending = std::move(next);
  }
  return errors;
}

void fail_on(const std::vector<std::string>& errors, const std::string& phase) {
  if (errors.empty()) return;
  throw Error(fmt::format("{} of the scenes failed in phase {}: {}", errors.size(), phase, fmt::join(errors, "; ")),
              "bench-recon", "fix the cause and rerun the phase (finished scenes are kept)");
}

// A scene already simulated with this seed, bin, scale and view count.
bool scene_matches(const fs::path& dir, const ReconBenchmarkConfig& c, uint64_t seed, const std::string& bin) {
  if (!io::looks_like_robi_scene(dir) || !fs::exists(io::sim_scene_file(dir))) return false;
  const nlohmann::json s = io::read_json_file(io::sim_scene_file(dir));
  const size_t expected_views =
      c.views_per_scene > 0 ? static_cast<size_t>(c.views_per_scene) : (bin == "full" ? 88u : 42u);
  // A damaged or foreign scene.json (wrong types included) is not a match: the scene is simulated again.
  if (!s.is_object()) return false;
  const auto is = [&](const char* key, auto&& test) { return s.contains(key) && test(s[key]); };
  return is("seed", [&](const nlohmann::json& v) { return v.is_number_unsigned() && v.get<uint64_t>() == seed; }) &&
         is("bin", [&](const nlohmann::json& v) { return v.is_string() && v.get<std::string>() == bin; }) &&
         is("scale", [&](const nlohmann::json& v) { return v.is_number() && v.get<double>() == c.image_scale; }) &&
         is("views", [&](const nlohmann::json& v) { return v.is_array() && v.size() == expected_views; });
}

// Ground-truth samples at half the voxel size (SPEC §9: 0.25 mm for the paper's 0.5 mm voxels),
// so that the outlier % per truth sample means the same at every scale.
eval::TruthConfig truth_config(const ReconBenchmarkConfig& c) {
  eval::TruthConfig t;
  t.sample_spacing_mm = c.fusion.grid.voxel_size_mm / 2.0;
  return t;
}

}  // namespace

void simulate_benchmark(const ReconBenchmarkConfig& c, std::ostream& log) {
  const fs::path data = c.work_dir / "data";
  const auto scenes = benchmark_scenes(c);
  auto done = [&](const BenchmarkScene& s) {
    return scene_matches(s.dir(data), c, c.seed + static_cast<uint64_t>(s.number), s.bin);
  };
  size_t reused = 0;
  for (const auto& s : scenes) reused += done(s) ? 1u : 0u;
  const auto errors = run_claimed(c, "simulate", scenes, done, [&](const BenchmarkScene& s) {
    const uint64_t seed = c.seed + static_cast<uint64_t>(s.number);
    sim::SimulationConfig sc;
    sc.out_dir = data;
    sc.object = s.part;
    sc.bin = s.bin;
    sc.first_scene = s.number;
    sc.scenes = 1;
    sc.views = c.views_per_scene;
    sc.scale = c.image_scale;
    sc.seed = seed;
    sc.overwrite = true;
    const auto t0 = std::chrono::steady_clock::now();
    const auto summary = sim::simulate(sc);
    log << fmt::format("simulated {} ({} bin, {} views, {} parts{}) in {:.1f} s\n", s.id(), s.bin,
                       summary.front().views, summary.front().objects,
                       summary.front().at_rest ? "" : ", pile not fully at rest", seconds_since(t0))
        << std::flush;  // a long phase: the log shows each scene as it is done
  }, log);
  if (reused > 0) log << reused << " scenes reused from " << data.string() << "\n";
  // Train and test read each part's model (<data>/Object_models/<part>.stl, written with its first
  // simulated scene): a data folder whose scenes were copied without it gets it written again,
  // from the same procedural part, instead of failing every train and test scene of the part.
  std::set<std::string> parts;
  for (const auto& s : scenes)
    if (done(s)) parts.insert(s.part);
  for (const auto& part : parts) {
    const fs::path model = data / "Object_models" / (part + ".stl");
    if (fs::exists(model)) continue;
    fs::create_directories(model.parent_path());
    sim::write_stl(model, sim::make_part(part).mesh);
    log << "wrote the missing object model " << model.string() << "\n";
  }
  fail_on(errors, "simulate");
}

void train_benchmark(const ReconBenchmarkConfig& c, std::ostream& log) {
  const fs::path data = c.work_dir / "data", train_dir = c.work_dir / "train";
  fs::create_directories(train_dir);
  std::vector<BenchmarkScene> train;
  for (const auto& s : benchmark_scenes(c))
    if (s.train) train.push_back(s);
  require(!train.empty(), "the train split is empty", "train_per_bin", "use 1 or more");
  for (const auto& s : train)
    require(io::looks_like_robi_scene(s.dir(data)), "train scene " + s.id() + " is missing", s.dir(data).string(),
            "run the simulate phase first");

  // 1. The inlier model of the train split (stereo::train_inlier_model, the defaults of
  //    train-inlier-model); kept when a killed run already wrote it (saved atomically, so it is whole).
  const fs::path model = train_dir / "inlier_model.json";
  if (io::TaskClaim claim = io::TaskClaim::wait_for(c.work_dir / "claims", "train-inlier-model"); !fs::exists(model)) {
    stereo::InlierTrainingConfig training;
    for (const auto& s : train) training.inputs.push_back(s.dir(data));
    log << "training the inlier model on " << train.size() << " scenes\n" << std::flush;
    const stereo::InlierTraining trained = stereo::train_inlier_model(training);
    trained.model.save(model);
    log << fmt::format("{} views, {} labelled pixels, inlier prior {:.4f} -> {}\n", trained.views,
                       trained.labelled_pixels, trained.model.prior_inlier(), model.string());
  }

  // 2. The sweep (eval::sweep_scene): per-scene metrics go to train/sweep/<scene>.json, so a
  //    killed run resumes at the next scene.
  eval::GateSweepConfig sweep;
  sweep.fusion = c.fusion;
  sweep.fusion.inlier_model = model.string();
  sweep.truth = truth_config(c);
  sweep.kappas = c.sweep_kappas;
  sweep.sigma_thresholds_mm = c.sweep_sigma_thresholds_mm;
  sweep.inlier_thresholds = c.sweep_inlier_thresholds;
  if (!c.sweep) {
    sweep.kappas = {c.fusion.psdf.kappa};
    sweep.sigma_thresholds_mm = {c.fusion.sigma_threshold_mm};
    sweep.inlier_thresholds = {c.fusion.inlier_threshold};
  }
  const fs::path sweep_dir = train_dir / "sweep";
  fs::create_directories(sweep_dir);
  auto swept = [&](const BenchmarkScene& s) {
    const fs::path done = sweep_dir / (s.id() + ".json");
    // Swept, with every gate of this grid (eval::SceneSweep::on_grid; one that lacks a gate is
    // swept again, one that holds more is kept whole and only this grid's gates are chosen from).
    if (!fs::exists(done)) return false;
    const nlohmann::json j = io::read_json_file(done);
    return j.contains("reference_tsdf") && eval::SceneSweep::from_json(j).on_grid(sweep).has_value();
  };
  const auto errors = run_claimed(c, "train", train, swept, [&](const BenchmarkScene& s) {
    const fs::path done = sweep_dir / (s.id() + ".json");
    const eval::SceneSweep r = eval::sweep_scene(io::read_robi_scene(s.dir(data)), s.id(), sweep);
    io::write_json_file(done, r.to_json(), 2);
    log << fmt::format("swept {} in {:.1f} s (observations {:.1f} s, integration into {} volumes {:.1f} s, "
                       "{} gates meshed and evaluated {:.1f} s)\n",
                       s.id(), r.seconds, r.observation_seconds, sweep.kappas.size() + 1, r.integrate_seconds,
                       r.points.size() + 2, r.gates_seconds)
        << std::flush;
  }, log);
  fail_on(errors, "train");

  // 3. The choice on the pooled train metrics (eval::choose_gate).
  std::vector<eval::SceneSweep> sweeps;
  for (const auto& s : train)
    sweeps.push_back(*eval::SceneSweep::from_json(io::read_json_file(sweep_dir / (s.id() + ".json"))).on_grid(sweep));
  const eval::GateChoice choice = eval::choose_gate(sweeps);
  nlohmann::json params = choice.to_json();
  params["inlier_model"] = fs::absolute(model).string();
  params["train_scenes"] = nlohmann::json::array();
  for (const auto& s : train) params["train_scenes"].push_back(s.id());
  io::write_json_file(train_dir / "params.json", params, 2);
  log << fmt::format("chosen on the train split: kappa {}, sigma_thr {} mm, pi_thr {} -> {}\n", choice.gate.kappa,
                     choice.gate.sigma_threshold_mm, choice.gate.inlier_threshold,
                     (train_dir / "params.json").string());
}

void test_benchmark(const ReconBenchmarkConfig& c, std::ostream& log) {
  const fs::path& work = c.work_dir;
  const fs::path data = work / "data";
  const auto params_path = work / "train" / "params.json";
  require(fs::exists(params_path), "the train phase has not run", params_path.string(),
          "run binfuse bench-recon --phase train first (or --phase all)");
  const nlohmann::json params = io::read_json_file(params_path);
  fusion::MethodConfig config = c.fusion;
  config.psdf.kappa = params["kappa"].get<double>();
  config.sigma_threshold_mm = params["sigma_threshold_mm"].get<double>();
  config.inlier_threshold = params["inlier_threshold"].get<double>();
  config.inlier_model = params["inlier_model"].get<std::string>();
  std::vector<BenchmarkScene> mine;
  size_t index = 0;
  for (const auto& s : benchmark_scenes(c))
    if (!s.train && index++ % static_cast<size_t>(c.shard_count) == static_cast<size_t>(c.shard_index))
      mine.push_back(s);
  fs::create_directories(work / "results");
  size_t kept = 0;
  for (const auto& s : mine) kept += fs::exists(work / "results" / (s.id() + ".json")) ? 1u : 0u;
  if (kept > 0) log << kept << " test scenes already evaluated (kept; delete their results/*.json to redo)\n";
  // The per-scene JSON is written last and atomically, after the meshes: when it exists the
  // scene is complete, and a killed run never leaves a half-written one.
  auto evaluated = [&](const BenchmarkScene& s) { return fs::exists(work / "results" / (s.id() + ".json")); };
  const auto errors = run_claimed(c, "test", mine, evaluated, [&](const BenchmarkScene& s) {
    const io::RobiScene scene = io::read_robi_scene(s.dir(data));
    eval::SceneEvaluationConfig e_config;
    e_config.methods = fusion::all_fusion_methods();
    e_config.fusion = config;
    e_config.convergence_every = c.convergence_every_views;
    e_config.truth = truth_config(c);
    e_config.mesh_dir = work / "fused" / s.part / ("Scene_" + std::to_string(s.number));
    // The observation cache only pays when a scene is fused again (keep_observation_cache);
    // writing it costs about 0.4 s per full-resolution view, so by default none is written.
    if (c.keep_observation_cache) e_config.observation_cache = work / "cache" / s.id();
    fs::create_directories(e_config.mesh_dir);
    const auto t0 = std::chrono::steady_clock::now();
    const eval::SceneEvaluation e = eval::evaluate_scene(scene, e_config);
    nlohmann::json j = e.to_json();
    j["seconds"] = seconds_since(t0);
    io::write_json_file(work / "results" / (s.id() + ".json"), j, 2);
    log << report::format_scene_table(e) << std::flush;
  }, log);
  fail_on(errors, "test");
}

std::vector<std::string> report_benchmark(const ReconBenchmarkConfig& c) {
  const fs::path& work = c.work_dir;
  std::vector<nlohmann::json> results;
  std::vector<std::string> missing;
  for (const auto& s : benchmark_scenes(c)) {
    if (s.train) continue;
    const auto path = work / "results" / (s.id() + ".json");
    if (fs::exists(path))
      results.push_back(io::read_json_file(path));
    else
      missing.push_back(s.id());
  }
  require(!results.empty(), "no per-scene results to merge", (work / "results").string(),
          "run the test phase first (all shards)");
  const auto params_path = work / "train" / "params.json";
  report::ReconReport r;
  r.table1 = eval::make_table1(results);
  r.convergence = eval::make_convergence_table(results);
  r.train = fs::exists(params_path) ? io::read_json_file(params_path) : nlohmann::json::object();
  r.scenes = results;
  r.missing = missing;
  r.settings = {{"preset", c.preset},
                {"scale", c.image_scale},
                {"full_bins", c.full_bins},
                {"low_bins", c.low_bins},
                {"train_per_bin", c.train_per_bin},
                {"views", c.views_per_scene > 0 ? nlohmann::json(c.views_per_scene)
                                                : nlohmann::json("all (88 full / 42 low)")},
                {"seed", c.seed},
                {"parts", c.parts},
                {"convergence_every", c.convergence_every_views},
                {"truth_sample_spacing_mm", truth_config(c).sample_spacing_mm},
                {"fusion", c.fusion_settings}};
  if (fs::exists(work / "phase_seconds.json")) r.phase_seconds = io::read_json_file(work / "phase_seconds.json");
  r.commit = c.commit.empty() ? report::current_commit() : c.commit;
  // Table 2 (bench-detect on the same data and fused meshes), when it has been run.
  const auto table2 = work / "detect" / "table2.json";
  if (fs::exists(table2)) r.detection = io::read_json_file(table2);
  report::write_recon_report(c.out_dir, r);
  return missing;
}

}  // namespace binfuse::bench
