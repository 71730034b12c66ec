#include "binfuse/eval/gate_sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "binfuse/core/error.h"
#include "binfuse/eval/gated_surface_metrics.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::eval {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr const char* kGateRules[3] = {
    "smallest mean distance with completeness >= TSDF w/ W_thr's and outliers <= TSDF's",
    "no gate met completeness >= W_thr's with outliers <= TSDF's: smallest mean distance with completeness >= "
    "W_thr's - 2 points and outliers <= W_thr's",
    "no gate met either rule: largest completeness - outlier %"};

bool same_gate(const GatePoint& a, const GatePoint& b) {
  return a.kappa == b.kappa && a.sigma_threshold_mm == b.sigma_threshold_mm && a.inlier_threshold == b.inlier_threshold;
}

}  // namespace

void GateSweepConfig::validate() const {
  require(!kappas.empty() && !sigma_thresholds_mm.empty() && !inlier_thresholds.empty(),
          "the gate sweep needs at least one kappa, sigma_thr and pi_thr", "GateSweepConfig",
          "give e.g. kappas {5, 10, 20}, sigma_thresholds_mm {0.75, 1, 1.5, 2}, inlier_thresholds {0.3, 0.5, 0.7}");
  for (double k : kappas)
    require(std::isfinite(k) && k > 0.0, "every kappa must be a positive number", "GateSweepConfig::kappas",
            "use e.g. 5, 10, 20");
  for (double s : sigma_thresholds_mm)
    require(std::isfinite(s) && s > 0.0, "every sigma threshold must be a positive number of mm",
            "GateSweepConfig::sigma_thresholds_mm", "use e.g. 0.75, 1, 1.5, 2");
  for (double p : inlier_thresholds)
    require(p >= 0.0 && p < 1.0, "every inlier threshold must lie in [0, 1)", "GateSweepConfig::inlier_thresholds",
            "use e.g. 0.3, 0.5, 0.7");
  require(sigma_thresholds_mm.size() * inlier_thresholds.size() <= fusion::GatedMesh::kMaxGates,
          "at most 64 gates per kappa", "GateSweepConfig", "sweep fewer sigma_thr x pi_thr pairs");
  fusion.validate();
}

std::optional<SceneSweep> SceneSweep::on_grid(const GateSweepConfig& grid) const {
  SceneSweep out = *this;
  out.points.clear();
  for (double k : grid.kappas)
    for (double s : grid.sigma_thresholds_mm)
      for (double p : grid.inlier_thresholds) {
        const auto it = std::find_if(points.begin(), points.end(), [&](const GatePoint& g) {
          return g.kappa == k && g.sigma_threshold_mm == s && g.inlier_threshold == p;
        });
        if (it == points.end()) return std::nullopt;
        out.points.push_back(*it);
      }
  return out;
}

nlohmann::json SceneSweep::to_json() const {
  nlohmann::json p = nlohmann::json::array();
  for (const auto& g : points)
    p.push_back({{"kappa", g.kappa},
                 {"sigma_threshold_mm", g.sigma_threshold_mm},
                 {"inlier_threshold", g.inlier_threshold},
                 {"metrics", g.metrics.to_json()}});
  return {{"scene", scene},
          {"reference_tsdf_wthr", reference_tsdf_wthr.to_json()},
          {"reference_tsdf", reference_tsdf.to_json()},
          {"points", p},
          {"seconds", seconds},
          {"observation_seconds", observation_seconds},
          {"integrate_seconds", integrate_seconds},
          {"gates_seconds", gates_seconds}};
}

SceneSweep SceneSweep::from_json(const nlohmann::json& j) {
  for (const char* key : {"scene", "reference_tsdf_wthr", "reference_tsdf", "points"})
    if (!j.is_object() || !j.contains(key))
      throw Error(std::string("a scene sweep has no '") + key + "'", "gate sweep JSON",
                  "delete the file: the train phase sweeps that scene again");
  SceneSweep s;
  s.scene = j["scene"].get<std::string>();
  s.reference_tsdf_wthr = SurfaceMetrics::from_json(j["reference_tsdf_wthr"]);
  s.reference_tsdf = SurfaceMetrics::from_json(j["reference_tsdf"]);
  for (const auto& q : j["points"])
    s.points.push_back({q.at("kappa").get<double>(), q.at("sigma_threshold_mm").get<double>(),
                        q.at("inlier_threshold").get<double>(), SurfaceMetrics::from_json(q.at("metrics"))});
  s.seconds = j.value("seconds", 0.0);
  s.observation_seconds = j.value("observation_seconds", 0.0);
  s.integrate_seconds = j.value("integrate_seconds", 0.0);
  s.gates_seconds = j.value("gates_seconds", 0.0);
  return s;
}

SceneSweep sweep_scene(const io::RobiScene& scene, const std::string& id, const GateSweepConfig& config) {
  config.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<size_t> views(scene.views.size());
  std::iota(views.begin(), views.end(), size_t{0});
  const TruthSurface truth = load_truth(scene, views, config.truth);
  const auto sequence = io::make_depth_sequence(scene);
  fusion::SceneFusionInputs inputs;
  inputs.sequence = sequence.get();
  inputs.robi = &scene;
  fusion::MethodConfig wthr = config.fusion;
  wthr.method = fusion::FusionMethod::TsdfWthr;
  std::vector<std::unique_ptr<fusion::SceneFusion>> volumes;
  volumes.push_back(fusion::make_scene_fusion(wthr, inputs));
  for (double k : config.kappas) {
    fusion::MethodConfig c = config.fusion;
    c.method = fusion::FusionMethod::Psdf;
    c.psdf.kappa = k;
    volumes.push_back(fusion::make_scene_fusion(c, inputs));
  }
  const stereo::InlierModel model = config.fusion.inlier_model.empty()
                                        ? stereo::InlierModel::builtin_default()
                                        : stereo::InlierModel::load(config.fusion.inlier_model);
  SceneSweep out;
  out.scene = id;
  for (size_t v : views) {
    auto t = std::chrono::steady_clock::now();
    const fusion::Observation obs = fusion::build_observation(scene, v, model);
    out.observation_seconds += seconds_since(t);
    t = std::chrono::steady_clock::now();
    for (auto& f : volumes) f->integrate(obs);
    out.integrate_seconds += seconds_since(t);
  }

  const auto t_gates = std::chrono::steady_clock::now();
  auto tsdf_metrics = [&](const std::string& what) {
    const Mesh mesh = volumes[0]->extract_mesh();
    return mesh.empty() ? empty_surface_metrics(truth) : evaluate_surface(mesh, truth, config.metrics, id + " " + what);
  };
  out.reference_tsdf_wthr = tsdf_metrics("tsdf-wthr");
  volumes[0]->set_weight_gate(1.0);  // the same volume meshed as plain TSDF
  out.reference_tsdf = tsdf_metrics("tsdf");
  std::vector<fusion::SurfaceGate> gates;
  for (double s : config.sigma_thresholds_mm)
    for (double p : config.inlier_thresholds) gates.push_back({s, p});
  for (size_t ki = 0; ki < config.kappas.size(); ++ki) {
    const fusion::GatedMesh gated = volumes[ki + 1]->extract_gated_mesh(gates);
    const std::vector<SurfaceMetrics> m = gated.mesh.empty()
                                              ? std::vector<SurfaceMetrics>(gates.size(), empty_surface_metrics(truth))
                                              : evaluate_gated_surface(gated, truth, config.metrics, id + " psdf");
    for (size_t g = 0; g < gates.size(); ++g)
      out.points.push_back({config.kappas[ki], gates[g].sigma_threshold_mm, gates[g].inlier_threshold, m[g]});
  }
  out.gates_seconds = seconds_since(t_gates);
  out.seconds = seconds_since(t0);
  return out;
}

nlohmann::json PooledMetrics::to_json() const {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"mean_distance_mm", number(mean_distance_mm)},
          {"outlier_pct", number(outlier_pct)},
          {"completeness_pct", number(completeness_pct)}};
}

PooledMetrics pool_metrics(const std::vector<SurfaceMetrics>& scenes) {
  double distance_sum = 0.0, inliers = 0.0, outliers = 0.0, samples = 0.0, reached = 0.0;
  for (const auto& m : scenes) {
    inliers += static_cast<double>(m.inliers);
    outliers += static_cast<double>(m.outliers);
    samples += static_cast<double>(m.truth_samples);
    reached += static_cast<double>(m.truth_samples_reached);
    if (m.inliers > 0) distance_sum += m.mean_distance_mm * static_cast<double>(m.inliers);
  }
  auto ratio = [](double x, double y, double s) { return y > 0 ? s * x / y : std::nan(""); };
  return {ratio(distance_sum, inliers, 1.0), ratio(outliers, samples, 100.0), ratio(reached, samples, 100.0)};
}

const char* GateChoice::rule() const { return kGateRules[tier]; }

nlohmann::json GateChoice::to_json() const {
  nlohmann::json s = nlohmann::json::array();
  for (const auto& [g, m] : sweep)
    s.push_back({{"kappa", g.kappa},
                 {"sigma_threshold_mm", g.sigma_threshold_mm},
                 {"inlier_threshold", g.inlier_threshold},
                 {"metrics", m.to_json()}});
  return {{"kappa", gate.kappa},
          {"sigma_threshold_mm", gate.sigma_threshold_mm},
          {"inlier_threshold", gate.inlier_threshold},
          {"rule", rule()},
          {"reference_tsdf_wthr", reference_tsdf_wthr.to_json()},
          {"reference_tsdf", reference_tsdf.to_json()},
          {"sweep", s}};
}

GateChoice choose_gate(const std::vector<SceneSweep>& scenes) {
  require(!scenes.empty(), "no train scene was swept", "choose_gate", "sweep the train scenes first");
  const std::vector<GatePoint>& grid = scenes.front().points;
  std::vector<SurfaceMetrics> wthr, tsdf;
  std::vector<std::vector<SurfaceMetrics>> per_gate(grid.size());
  for (const auto& s : scenes) {
    require(s.points.size() == grid.size(), "scene " + s.scene + " was swept over other gates than " +
                                                scenes.front().scene,
            "choose_gate", "delete its train/sweep/<scene>.json so that it is swept again");
    wthr.push_back(s.reference_tsdf_wthr);
    tsdf.push_back(s.reference_tsdf);
    for (size_t i = 0; i < grid.size(); ++i) {
      require(same_gate(s.points[i], grid[i]),
              "scene " + s.scene + " was swept over other gates than " + scenes.front().scene, "choose_gate",
              "delete its train/sweep/<scene>.json so that it is swept again");
      per_gate[i].push_back(s.points[i].metrics);
    }
  }
  GateChoice c;
  c.reference_tsdf_wthr = pool_metrics(wthr);
  c.reference_tsdf = pool_metrics(tsdf);
  const double ref_c = c.reference_tsdf_wthr.completeness_pct, ref_o = c.reference_tsdf_wthr.outlier_pct;
  const double tsdf_o = c.reference_tsdf.outlier_pct;
  int best = -1, best_tier = 3;
  double best_score = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < grid.size(); ++i) {
    GatePoint g = grid[i];
    g.metrics = {};
    const PooledMetrics m = pool_metrics(per_gate[i]);
    c.sweep.push_back({g, m});
    const double d = m.mean_distance_mm, cp = m.completeness_pct, o = m.outlier_pct;
    if (!std::isfinite(d)) continue;
    const int tier = cp >= ref_c && o <= tsdf_o ? 0 : (cp >= ref_c - 2.0 && o <= ref_o ? 1 : 2);
    const double score = tier < 2 ? d : -(cp - o);
    if (tier < best_tier || (tier == best_tier && score < best_score))
      best = static_cast<int>(i), best_score = score, best_tier = tier;
  }
  require(best >= 0, "no PSDF gate of the sweep gave a surface", "choose_gate", "check the train scenes");
  c.gate = c.sweep[static_cast<size_t>(best)].first;
  c.tier = best_tier;
  return c;
}

}  // namespace binfuse::eval
