#include "binfuse/eval/nbv_benchmark.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "binfuse/core/error.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/json_util.h"
#include "binfuse/nbv/view_source.h"

namespace binfuse::eval {

void NbvBenchmarkConfig::validate() const {
  require(!checkpoints.empty() && std::is_sorted(checkpoints.begin(), checkpoints.end()) && checkpoints.front() >= 1,
          "checkpoints must be an increasing list of view counts >= 1", "checkpoints", "use e.g. 1,2,4,8,12,20,30");
  require(std::isfinite(oracle_tolerance_mm) && oracle_tolerance_mm > 0.0, "the oracle tolerance must be > 0 mm",
          "oracle_tolerance_mm", "use e.g. 1");
  require(fusion::is_psdf(fusion.method), "the curves are of PSDF fusion; " + fusion::to_string(fusion.method) + " is not",
          "method", "use psdf");
  fusion.validate();
  utility.validate();
  truth.validate();
  metrics.validate();
  detector.validate("detector.");
}

std::vector<size_t> coverage_order(const std::vector<Eigen::Vector3d>& centres, size_t start, size_t count) {
  const size_t n = centres.size();
  std::vector<size_t> order{start};
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::vector<uint8_t> taken(n, 0);
  taken[start] = 1;
  while (order.size() < std::min(count, n)) {
    size_t best = n;
    for (size_t i = 0; i < n; ++i) {
      if (taken[i]) continue;
      nearest[i] = std::min(nearest[i], (centres[i] - centres[order.back()]).norm());
      if (best == n || nearest[i] > nearest[best]) best = i;
    }
    taken[best] = 1;
    order.push_back(best);
  }
  return order;
}

std::vector<size_t> oracle_order(const std::vector<std::vector<uint32_t>>& measured, size_t samples, size_t start,
                                 size_t count) {
  const size_t n = measured.size();
  std::vector<uint8_t> covered(samples, 0), taken(n, 0);
  std::vector<size_t> order;
  auto take = [&](size_t v) {
    taken[v] = 1;
    order.push_back(v);
    for (uint32_t s : measured[v]) covered[s] = 1;
  };
  take(start);
  while (order.size() < std::min(count, n)) {
    size_t best = n, best_gain = 0;
    for (size_t v = 0; v < n; ++v) {
      if (taken[v]) continue;
      size_t gain = 0;
      for (uint32_t s : measured[v]) gain += covered[s] ? 0u : 1u;
      if (best == n || gain > best_gain) {
        best = v;
        best_gain = gain;
      }
    }
    take(best);
  }
  return order;
}

namespace {

// The truth samples each view's raw depth measures (oracle_order's input).
std::vector<std::vector<uint32_t>> measured_samples(const io::RobiScene& scene, const TruthSurface& truth, double tol) {
  std::vector<std::vector<uint32_t>> out(scene.views.size());
  const Camera& cam = scene.rig.left;
  tbb::parallel_for(size_t{0}, scene.views.size(), [&](size_t v) {
    const DepthImage raw = scene.load_depth(v);
    const Pose T_cw = scene.views[v].T_world_camera.inverse();
    for (size_t i = 0; i < truth.samples.size(); ++i) {
      const Eigen::Vector3d p = T_cw * truth.samples[i].cast<double>();
      if (!(p.z() > 0.0)) continue;
      const Eigen::Vector2d uv = cam.project(p);
      const long x = std::lround(uv.x()), y = std::lround(uv.y());
      if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
      const float z = raw(static_cast<int>(y), static_cast<int>(x));
      if (is_valid_depth(z) && std::abs(static_cast<double>(z) - p.z()) <= tol) out[v].push_back(static_cast<uint32_t>(i));
    }
  });
  return out;
}

// Observations computed once per view, shared by the planner and every order.
class CachedSource final : public nbv::ViewSource {
 public:
  CachedSource(nbv::RobiViewSource& inner, size_t n) : inner_(inner), cache_(n) {}
  size_t size() const override { return inner_.size(); }
  std::string name(size_t i) const override { return inner_.name(i); }
  nbv::SensorPose sensor(size_t i) const override { return inner_.sensor(i); }
  const Camera& camera() const override { return inner_.camera(); }
  std::optional<Eigen::AlignedBox3d> bin_box() const override { return inner_.bin_box(); }
  fusion::Observation observe(size_t i) override { return get(i); }
  const fusion::Observation& get(size_t i) {
    if (!cache_.at(i)) {
      cache_[i] = inner_.observe(i);
      cache_[i]->confidence.release();  // not needed for fusion; a fifth of the memory
    }
    return *cache_[i];
  }

 private:
  nbv::RobiViewSource& inner_;
  std::vector<std::optional<fusion::Observation>> cache_;
};

// The detection of each checkpoint's mesh (SceneDetector on its vertices and normals), once per
// sequence of fused views: the same views fused in the same order give the same mesh (the grid
// allocates its blocks in sorted key order and each integration is deterministic).
class CheckpointDetection {
 public:
  CheckpointDetection(const SceneDetector& detector, std::string scene) : detector_(detector), scene_(std::move(scene)) {}
  PointDetection operator()(const std::vector<size_t>& fused, const Mesh& mesh) {
    auto it = done_.find(fused);
    if (it != done_.end()) return it->second;
    const DetectionRun run =
        detector_.detect(cloud_from_mesh(mesh), "psdf", fmt::format("{} PSDF of {} views", scene_, fused.size()));
    return done_[fused] = {run.visib_05.matched, run.visib_05.counted, run.seconds, run.failure};
  }

 private:
  const SceneDetector& detector_;
  std::string scene_;
  std::map<std::vector<size_t>, PointDetection> done_;
};

std::vector<CurvePoint> fuse_curve(const std::vector<size_t>& order, const std::vector<size_t>& checkpoints,
                                   CachedSource& source, const NbvBenchmarkConfig& c, const TruthSurface& truth,
                                   CheckpointDetection* detection) {
  fusion::SparseGrid<fusion::PsdfVoxel> grid(c.fusion.grid);
  const fusion::PsdfConfig psdf = c.fusion.psdf_config();
  const fusion::PsdfSurface gate{static_cast<float>(c.fusion.sigma_threshold_mm), static_cast<float>(c.fusion.inlier_threshold)};
  std::vector<CurvePoint> points;
  for (size_t k = 0; k < order.size(); ++k) {
    const fusion::Observation& o = source.get(order[k]);
    const fusion::PsdfPolicy policy(psdf, o.sigma_mm, o.inlier_probability);
    fusion::integrate(grid, o.depth_mm, o.camera, o.T_world_camera, c.fusion.integration, policy);
    if (!std::binary_search(checkpoints.begin(), checkpoints.end(), k + 1)) continue;
    const Mesh mesh = fusion::extract_mesh(grid, gate);
    CurvePoint p{k + 1, mesh.vertices.empty() ? empty_surface_metrics(truth) : evaluate_surface(mesh, truth, c.metrics), {}};
    if (detection) p.detection = (*detection)({order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k + 1)}, mesh);
    points.push_back(std::move(p));
  }
  return points;
}

}  // namespace

SceneNbvCurves nbv_curves(const io::RobiScene& scene, const NbvBenchmarkConfig& config,
                          std::map<std::string, LoadedModel>* models) {
  config.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = scene.views.size();
  require(n >= 2, "a scene of " + std::to_string(n) + " view(s) leaves no order to plan", scene.scene_dir.string(),
          "give a scene with a dome of views");
  SceneNbvCurves out;
  out.scene = scene.object_name + "/" + scene.scene_dir.filename().string();
  out.views = n;
  out.bin = bin_of(scene);
  std::vector<size_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = i;
  const TruthSurface truth = load_truth(scene, all, config.truth);
  // The detector before any fusion, so that a scene it cannot run on fails at once.
  std::map<std::string, LoadedModel> own_models;
  std::optional<SceneDetector> detector;
  std::optional<CheckpointDetection> detection;
  if (config.detection) {
    detector.emplace(scene, part_model(scene, scene.object_name, config.detector, models ? *models : own_models, "detector."),
                     config.detector);
    detection.emplace(*detector, out.scene);
  }
  CheckpointDetection* detect = detection ? &*detection : nullptr;
  const size_t last = std::min(n, config.checkpoints.back());
  std::vector<size_t> checkpoints;
  for (size_t k : config.checkpoints)
    if (k <= n) checkpoints.push_back(k);

  const stereo::InlierModel inliers = config.fusion.inlier_model.empty() ? stereo::InlierModel::builtin_default()
                                                                         : stereo::InlierModel::load(config.fusion.inlier_model);
  nbv::RobiViewSource robi(scene, inliers);
  CachedSource source(robi, n);
  const nbv::MatchModel match = config.match_model.empty() ? nbv::MatchModel::built_in() : nbv::MatchModel::load(config.match_model);

  // The orders.
  std::vector<OrderCurve> orders;
  {
    fusion::SparseGrid<fusion::PsdfVoxel> grid(config.fusion.grid);
    const fusion::PsdfConfig psdf = config.fusion.psdf_config();
    nbv::PlanConfig plan;
    plan.budget_views = last;
    plan.utility = config.utility;
    const nbv::Plan p = nbv::plan_views(source, {grid, psdf, config.fusion.integration}, match, plan);
    OrderCurve c{"nbv", 0, {}, {}};
    for (const auto& s : p.steps) c.order.push_back(s.view);
    orders.push_back(c);
  }
  orders.push_back({"dome", 0, std::vector<size_t>(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(last)), {}});
  for (uint64_t seed : config.random_seeds) {
    std::vector<size_t> rest(all.begin() + 1, all.end());
    std::mt19937_64 rng(seed);
    std::shuffle(rest.begin(), rest.end(), rng);
    std::vector<size_t> order{0};
    order.insert(order.end(), rest.begin(), rest.begin() + static_cast<std::ptrdiff_t>(last - 1));
    orders.push_back({"random", seed, order, {}});
  }
  std::vector<Eigen::Vector3d> centres;
  for (const auto& v : scene.views) centres.push_back(v.T_world_camera.translation());
  orders.push_back({"coverage", 0, coverage_order(centres, 0, last), {}});
  orders.push_back({"oracle", 0, oracle_order(measured_samples(scene, truth, config.oracle_tolerance_mm), truth.samples.size(), 0, last), {}});

  for (OrderCurve& c : orders) c.points = fuse_curve(c.order, checkpoints, source, config, truth, detect);
  out.curves = std::move(orders);
  out.all_views = fuse_curve(all, {n}, source, config, truth, detect).front();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

nlohmann::json point_json(size_t views, double completeness, double mean, double outliers) {
  return {{"views", views},
          {"completeness_pct", completeness},
          {"mean_distance_mm", mean},
          {"outlier_pct", outliers},
          {"detection_pct", nullptr}};
}

// Detection counts summed over points; incomplete when one of them was not measured.
struct DetectionSum {
  long matched = 0, instances = 0;
  size_t points = 0;
  bool complete = true;
  void add(const std::optional<PointDetection>& d) {
    ++points;
    if (!d) {
      complete = false;
      return;
    }
    matched += d->matched;
    instances += d->instances;
  }
  // 100 matched / instances; none when incomplete, empty or no instance counted.
  std::optional<double> percent() const {
    if (!complete || points == 0 || instances <= 0) return std::nullopt;
    return 100.0 * static_cast<double>(matched) / static_cast<double>(instances);
  }
  void write(nlohmann::json& j) const {
    const auto pct = percent();
    j["detection_pct"] = pct ? nlohmann::json(*pct) : nlohmann::json(nullptr);
    if (complete && points > 0) {
      j["detection_matched"] = matched;
      j["detection_instances"] = instances;
    }
  }
};

struct Acc {
  std::vector<double> c, m, o;
  DetectionSum d;
  void add(const CurvePoint& p) {
    const SurfaceMetrics& s = p.metrics;
    c.push_back(s.completeness_pct);
    if (std::isfinite(s.mean_distance_mm)) m.push_back(s.mean_distance_mm);
    if (std::isfinite(s.outlier_pct)) o.push_back(s.outlier_pct);
    d.add(p.detection);
  }
};

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}
double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() < 2 ? 0.0 : std::sqrt(s / static_cast<double>(v.size() - 1));
}

nlohmann::json metrics_json(const CurvePoint& p) {
  nlohmann::json j = point_json(p.views, p.metrics.completeness_pct, p.metrics.mean_distance_mm, p.metrics.outlier_pct);
  j["vertices"] = p.metrics.reconstructed_vertices;
  j["truth_samples"] = p.metrics.truth_samples;
  j["truth_samples_reached"] = p.metrics.truth_samples_reached;
  if (p.detection) {
    DetectionSum one;
    one.add(p.detection);
    one.write(j);
    j["detection_seconds"] = p.detection->seconds;
    if (!p.detection->failure.empty()) j["detection_failure"] = p.detection->failure;
  }
  return j;
}

CurvePoint point_from_json(const nlohmann::json& j) {
  CurvePoint p;
  p.views = j.at("views").get<size_t>();
  auto num = [&](const char* k) { return j.at(k).is_null() ? std::nan("") : j.at(k).get<double>(); };
  p.metrics.completeness_pct = num("completeness_pct");
  p.metrics.mean_distance_mm = num("mean_distance_mm");
  p.metrics.outlier_pct = num("outlier_pct");
  p.metrics.reconstructed_vertices = j.value("vertices", size_t{0});
  p.metrics.truth_samples = j.value("truth_samples", size_t{0});
  p.metrics.truth_samples_reached = j.value("truth_samples_reached", size_t{0});
  if (j.contains("detection_matched"))  // absent in files written before detection was measured
    p.detection = PointDetection{j.at("detection_matched").get<int>(), j.at("detection_instances").get<int>(),
                                 j.at("detection_seconds").get<double>(), j.value("detection_failure", std::string())};
  return p;
}

}  // namespace

nlohmann::json to_json(const SceneNbvCurves& s) {
  nlohmann::json r = {{"scene", s.scene}, {"bin", s.bin}, {"views", s.views}, {"seconds", s.seconds},
                      {"curves", nlohmann::json::array()}, {"all_views", metrics_json(s.all_views)}};
  for (const auto& c : s.curves) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : c.points) pts.push_back(metrics_json(p));
    r["curves"].push_back({{"strategy", c.strategy}, {"seed", c.seed}, {"order", c.order}, {"points", pts}});
  }
  return r;
}

SceneNbvCurves scene_nbv_curves_from_json(const nlohmann::json& j, const std::string& where) {
  try {
    SceneNbvCurves s;
    s.scene = j.at("scene").get<std::string>();
    s.bin = j.at("bin").get<std::string>();
    s.views = j.at("views").get<size_t>();
    s.seconds = j.at("seconds").get<double>();
    s.all_views = point_from_json(j.at("all_views"));
    for (const auto& c : j.at("curves")) {
      OrderCurve o;
      o.strategy = c.at("strategy").get<std::string>();
      o.seed = c.at("seed").get<uint64_t>();
      o.order = c.at("order").get<std::vector<size_t>>();
      for (const auto& p : c.at("points")) o.points.push_back(point_from_json(p));
      s.curves.push_back(std::move(o));
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("malformed per-scene curves: ") + e.what(), where, "delete the file; bench-nbv recomputes it");
  }
}

std::vector<NbvSceneRun> run_nbv_benchmark(const std::filesystem::path& data, const std::string& scenes,
                                           const std::filesystem::path& work, const NbvBenchmarkConfig& config,
                                           const std::function<void(const NbvSceneRun&)>& on_scene) {
  config.validate();
  const std::vector<SceneRef> refs = detection_scenes(data, {}, scenes);
  std::filesystem::create_directories(work);
  std::vector<NbvSceneRun> runs;
  std::map<std::string, LoadedModel> models;  // each part's detection model, loaded once
  for (const SceneRef& s : refs) {
    NbvSceneRun r;
    r.id = s.id();
    r.file = work / (s.part + "_Scene_" + std::to_string(s.number) + ".json");
    if (std::filesystem::exists(r.file)) {
      r.curves = scene_nbv_curves_from_json(io::read_json_file(r.file), r.file.string());
      r.reused = true;
    } else {
      r.curves = nbv_curves(io::read_robi_scene(data / s.part / ("Scene_" + std::to_string(s.number))), config, &models);
      io::write_json_file(r.file, to_json(r.curves), 1);
    }
    runs.push_back(std::move(r));
    if (on_scene) on_scene(runs.back());
  }
  return runs;
}

nlohmann::json nbv_results_json(const std::vector<SceneNbvCurves>& scenes, const NbvBenchmarkConfig& config) {
  nlohmann::json curves, all_views, rows = nlohmann::json::array();
  for (const std::string bin : {"full", "low", "total"}) {
    auto in_bin = [&](const SceneNbvCurves& s) { return bin == "total" || s.bin == bin; };
    for (const NbvStrategy& kind : kNbvStrategies) {
      const std::string strategy = kind.name;
      // (views -> metrics of every scene and seed), random: per-seed means first, then over seeds.
      std::map<size_t, Acc> acc;
      std::map<size_t, std::map<uint64_t, Acc>> by_seed;
      for (const auto& s : scenes) {
        if (!in_bin(s)) continue;
        for (const auto& c : s.curves) {
          if (c.strategy != strategy) continue;
          for (const auto& p : c.points) {
            acc[p.views].add(p);
            by_seed[p.views][c.seed].add(p);
          }
        }
      }
      nlohmann::json list = nlohmann::json::array();
      for (const auto& [views, a] : acc) {
        nlohmann::json j = point_json(views, mean_of(a.c), mean_of(a.m), mean_of(a.o));
        a.d.write(j);
        if (strategy == "random") {
          std::vector<double> cs, ms, os, ds;
          bool every_seed = true;
          for (const auto& [seed, b] : by_seed[views]) {
            cs.push_back(mean_of(b.c));
            ms.push_back(mean_of(b.m));
            os.push_back(mean_of(b.o));
            const auto pct = b.d.percent();
            if (pct) ds.push_back(*pct);
            every_seed = every_seed && pct.has_value();
          }
          j["completeness_pct_sd"] = sd_of(cs);
          j["mean_distance_mm_sd"] = sd_of(ms);
          j["outlier_pct_sd"] = sd_of(os);
          // Each seed's rate pooled over the scenes, then the mean and spread over seeds; the counts
          // are per seed too (their means: a.d summed every seed's).
          j["detection_pct"] = every_seed && !ds.empty() ? nlohmann::json(mean_of(ds)) : nlohmann::json(nullptr);
          if (j.contains("detection_matched") && !cs.empty()) {
            const auto seeds = static_cast<double>(cs.size());
            j["detection_matched"] = static_cast<double>(a.d.matched) / seeds;
            j["detection_instances"] = static_cast<double>(a.d.instances) / seeds;
          }
          j["detection_pct_sd"] = every_seed && !ds.empty() ? nlohmann::json(sd_of(ds)) : nlohmann::json(nullptr);
          j["seeds"] = cs.size();
        }
        list.push_back(j);
      }
      curves[strategy][bin] = list;
    }
    Acc a;
    size_t count = 0;
    for (const auto& s : scenes)
      if (in_bin(s)) {
        a.add(s.all_views);
        ++count;
      }
    all_views[bin] = count ? point_json(0, mean_of(a.c), mean_of(a.m), mean_of(a.o)) : nlohmann::json(nullptr);
    if (count) {
      a.d.write(all_views[bin]);
      all_views[bin]["scenes"] = count;
    }
  }
  std::vector<double> seconds;  // of every point with a detection (a run shared by orders at each of them)
  for (const auto& s : scenes) {
    rows.push_back(to_json(s));
    for (const auto& c : s.curves)
      for (const auto& p : c.points)
        if (p.detection) seconds.push_back(p.detection->seconds);
    if (s.all_views.detection) seconds.push_back(s.all_views.detection->seconds);
  }
  const pose::PpfConfig& ppf = config.detector.ppf;
  nlohmann::json detection = {
      {"measured", !seconds.empty()},  // what the per-scene results hold (reused files may predate it)
      {"protocol", "bench-detect's (Table 2, SPEC §10.2) on the PSDF mesh of each checkpoint: top-k by score, greedy "
                   "one-to-one, error < 0.1 d (ADD, ADD-S for symmetric parts), k = instances with visib_fract >= 0.5 "
                   "in the top-centre view; detection_pct = matched / instances summed over the bin's scenes, null "
                   "when a scene was not measured"},
      {"sampling_ratio", ppf.model.sampling_ratio}, {"angle_bins", ppf.model.angle_bins},
      {"reference_point_step", ppf.reference_point_step}, {"icp", config.detector.icp},
      {"floor_margin_mm", config.detector.floor_margin_mm},
      {"mean_seconds", seconds.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean_of(seconds))}};
  return {{"curves", curves},
          {"all_views", all_views},
          {"scenes", rows},
          {"settings",
           {{"checkpoints", config.checkpoints},
            {"random_seeds", config.random_seeds},
            {"voxel_mm", config.fusion.grid.voxel_size_mm},
            {"truncation_mm", config.fusion.integration.truncation_mm},
            {"sdf_distance", fusion::to_string(config.fusion.integration.distance)},
            {"oracle_tolerance_mm", config.oracle_tolerance_mm},
            {"detection", detection}}}};
}

}  // namespace binfuse::eval
