// The PSDF gate sweep of the reconstruction benchmark's train split (docs/evaluation.md, "PSDF
// parameters"): per train scene one pass over its views fuses TSDF (one volume gives the TSDF w/
// W_thr and plain TSDF references) and one PSDF volume per kappa (the only parameter that changes
// the volume), and every (kappa, sigma_thr, pi_thr) gate is evaluated against the truth (one
// meshing per kappa: fusion/gated_mesh.h). choose_gate then picks one gate on the metrics pooled
// over the train scenes.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/eval/surface_metrics.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/io/robi.h"

namespace binfuse::eval {

// The sweep's default grid (GateSweepConfig's, and bench-recon's unless --sweep-* is given).
inline std::vector<double> default_sweep_kappas() { return {5, 10, 20}; }
inline std::vector<double> default_sweep_sigma_thresholds_mm() { return {0.75, 1.0, 1.5, 2.0}; }
inline std::vector<double> default_sweep_inlier_thresholds() { return {0.3, 0.5, 0.7}; }

struct GateSweepConfig {
  fusion::MethodConfig fusion;  // grid, truncation, W_thr, inlier model; method, kappa and gate are swept
  std::vector<double> kappas = default_sweep_kappas();
  std::vector<double> sigma_thresholds_mm = default_sweep_sigma_thresholds_mm();
  std::vector<double> inlier_thresholds = default_sweep_inlier_thresholds();
  TruthConfig truth;
  SurfaceMetricsConfig metrics;
  // Throws binfuse::Error naming the field: empty lists, kappa <= 0, sigma_thr <= 0, pi_thr outside
  // [0, 1), more than 64 gates per kappa.
  void validate() const;
};

struct GatePoint {
  double kappa = 0.0, sigma_threshold_mm = 0.0, inlier_threshold = 0.0;
  SurfaceMetrics metrics;
};

struct SceneSweep {
  std::string scene;
  SurfaceMetrics reference_tsdf_wthr, reference_tsdf;
  std::vector<GatePoint> points;  // kappa-major, then sigma_thr, then pi_thr
  double seconds = 0.0, observation_seconds = 0.0, integrate_seconds = 0.0, gates_seconds = 0.0;
  nlohmann::json to_json() const;
  // Throws binfuse::Error naming the missing key.
  static SceneSweep from_json(const nlohmann::json& j);
  // This sweep restricted to the gates of `grid` (its kappas x sigma_thr x pi_thr, in sweep_scene's
  // order), or nothing when one of them is missing: a per-scene file swept on a grid that holds the
  // requested one is reused (a --no-sweep run does not replace a full sweep), one that lacks a
  // gate is swept again, and the choice never mixes two grids.
  std::optional<SceneSweep> on_grid(const GateSweepConfig& grid) const;
};

// Fuses every view of `scene` (all of them) into the volumes and evaluates every gate; `id` names
// the scene in messages.
SceneSweep sweep_scene(const io::RobiScene& scene, const std::string& id, const GateSweepConfig& config);

// Metrics pooled over scenes: mean distance over all inliers, outliers and reached samples over
// all truth samples (NaN when the denominator is 0).
struct PooledMetrics {
  double mean_distance_mm = 0.0, outlier_pct = 0.0, completeness_pct = 0.0;
  nlohmann::json to_json() const;
};
PooledMetrics pool_metrics(const std::vector<SurfaceMetrics>& scenes);

struct GateChoice {
  GatePoint gate;  // metrics: none (see `sweep`)
  int tier = 0;    // which rule chose it (kGateRules)
  PooledMetrics reference_tsdf_wthr, reference_tsdf;
  std::vector<std::pair<GatePoint, PooledMetrics>> sweep;  // every gate, pooled
  const char* rule() const;
  // The fields of the benchmark's train/params.json (kappa, sigma_threshold_mm, inlier_threshold,
  // rule, reference_tsdf_wthr, reference_tsdf, sweep).
  nlohmann::json to_json() const;
};

// The rule, in tiers: (0) the smallest mean distance among the gates at least as complete as TSDF
// w/ W_thr and with no more outliers than TSDF (issue 13's targets: the gate must not trade
// surface for accuracy); else (1) the smallest mean distance among those within 2 points of
// W_thr's completeness and with no more outliers than W_thr; else (2) the largest completeness -
// outlier %. Throws binfuse::Error when there are no scenes, the scenes were swept over different
// gates, or no gate gave a surface.
GateChoice choose_gate(const std::vector<SceneSweep>& scenes);

}  // namespace binfuse::eval
