// The proof of next-best-view planning (issue 15 item 3, the library behind `binfuse bench-nbv`):
// on a ROBI scene, the curves of completeness, mean distance and outliers of the PSDF against the
// number of fused views for five view orders, each starting at the top-centre view 0:
//   nbv       nbv::plan_views (the PSDF's expected information gain x the match model)
//   dome      the capture order (list.txt)
//   random    view 0, then a random permutation of the others (one curve per seed; the report
//             gives the mean and spread)
//   coverage  the farthest next viewpoint: the candidate whose camera centre is farthest from every
//             chosen one (a pure coverage heuristic, blind to the volume)
//   oracle    the view that measures the most truth samples not yet measured (a sample is measured
//             by a view when its raw depth at the sample's pixel lies within oracle_tolerance_mm of
//             the sample's depth: the true completeness gain of a view, before fusion; the upper
//             bound a planner without the truth can approach)
// Every order is fused the same way (PSDF, the method's gate) and evaluated at each checkpoint
// against the truth seen in all of the scene's views, so completeness is relative to the whole dome.
// Observations are computed once per view and shared by the orders.
// At each checkpoint (and all views) the PPF detection rate of the mesh too, with Table 2's protocol
// (bench-detect's SceneDetector, eval/detection_benchmark.h): the part's model trained from
// <data>/Object_models/<part>.stl with the same settings and model cache, the mesh's vertices and
// normals as the scene cloud, cropped to the bin interior; the top-k hypotheses (k = instances with
// visib_fract >= 0.5 in the top-centre view) matched greedily one to one, error ADD (ADD-S for a
// symmetric part) below 0.1 d.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/eval/detection_benchmark.h"
#include "binfuse/eval/surface_metrics.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/io/robi.h"
#include "binfuse/nbv/planner.h"

namespace binfuse::eval {

struct NbvBenchmarkConfig {
  std::vector<size_t> checkpoints = {1, 2, 3, 4, 6, 8, 10, 12, 15, 20, 25, 30};  // views fused
  std::vector<uint64_t> random_seeds = {1, 2, 3, 4, 5};
  fusion::MethodConfig fusion = [] {
    fusion::MethodConfig m;
    m.method = fusion::FusionMethod::Psdf;
    return m;
  }();
  nbv::UtilityConfig utility;
  std::string match_model;            // empty: nbv::MatchModel::built_in()
  double oracle_tolerance_mm = 1.0;
  TruthConfig truth;
  SurfaceMetricsConfig metrics;
  bool detection = true;      // measure the PPF detection rate at every checkpoint (off: null)
  DetectorSettings detector;  // bench-detect's defaults; model_cache_dir empty: each part trained once per run
  void validate() const;  // Error naming the field (the detector's as detector.<field>)
};

// The PPF detection on one checkpoint's mesh (Table 2's protocol, visib_fract >= 0.5).
struct PointDetection {
  int matched = 0;       // instances found (error < 0.1 d, one-to-one)
  int instances = 0;     // k: the instances with visib_fract >= 0.5 in the top-centre view
  double seconds = 0.0;  // the detector with ICP, not the model's loading
  std::string failure;   // the detector's error (e.g. an empty mesh): counted as no detection
};

struct CurvePoint {
  size_t views = 0;
  SurfaceMetrics metrics;
  std::optional<PointDetection> detection;  // none: not measured (detection off, or an older per-scene file)
};

// The view orders bench-nbv compares, in the order its results, the HTML report and the plots list
// them, with the label a reader sees (short enough for the PNG plots' legend box). A strategy's
// index here is its colour in both drawings.
struct NbvStrategy {
  const char* name;   // the key in OrderCurve::strategy and in the pooled results' curves
  const char* label;  // legends
};
inline constexpr NbvStrategy kNbvStrategies[] = {{"nbv", "next-best-view"},
                                                 {"dome", "dome order"},
                                                 {"random", "random"},
                                                 {"coverage", "coverage"},
                                                 {"oracle", "oracle"}};

struct OrderCurve {
  std::string strategy;  // a name of kNbvStrategies
  uint64_t seed = 0;     // random only
  std::vector<size_t> order;  // the views in fusion order (up to the last checkpoint)
  std::vector<CurvePoint> points;
};

struct SceneNbvCurves {
  std::string scene, bin;
  size_t views = 0;
  std::vector<OrderCurve> curves;
  CurvePoint all_views;
  double seconds = 0.0;
};

// Throws binfuse::Error naming the scene when it has fewer than 2 views or no truth, and, with
// detection on, as part_model and SceneDetector do (no model file, no Sim/visibility.json), before
// any view is fused. `models` (optional) keeps the trained models across scenes (part_model).
// Orders whose first N views are the same views in the same order fuse the same mesh; its
// detection is run once and shared (every order's checkpoint 1 is view 0 alone).
SceneNbvCurves nbv_curves(const io::RobiScene& scene, const NbvBenchmarkConfig& config,
                          std::map<std::string, LoadedModel>* models = nullptr);

// The orders on their own (exposed for tests): farthest next viewpoint, and the oracle's greedy
// cover of measured truth samples (measured[v] = the sample indices view v measures).
std::vector<size_t> coverage_order(const std::vector<Eigen::Vector3d>& centres, size_t start, size_t count);
std::vector<size_t> oracle_order(const std::vector<std::vector<uint32_t>>& measured, size_t samples, size_t start,
                                 size_t count);

// One scene's curves as JSON (the per-scene file of bench-nbv's work folder) and back: completeness,
// mean distance, outliers and the counts behind them per point, the detection (detection_pct,
// detection_matched, detection_instances, detection_seconds, detection_failure; a point without
// detection_matched, e.g. from a file written before detection was measured, reads as not
// measured), the orders. from_json throws binfuse::Error naming `where` for a malformed file.
nlohmann::json to_json(const SceneNbvCurves& scene);
SceneNbvCurves scene_nbv_curves_from_json(const nlohmann::json& j, const std::string& where);

// bench-nbv over a data set: every scene of `scenes` (detection_scenes' spec over `data`: all, or a
// list such as Gear/Scene_2,Zigzag/Scene_3), each from its per-scene file work/<part>_Scene_<n>.json
// when that exists (so a killed run resumes; the file is used as it is, with or without detection),
// else computed with nbv_curves (one model cache for all scenes) and written there before the next
// scene starts. on_scene (optional) is called after each scene, in order. Throws
// binfuse::Error as detection_scenes does, and naming a per-scene file that does not parse.
struct NbvSceneRun {
  std::string id;              // Part/Scene_<n>
  std::filesystem::path file;  // its per-scene file in `work`
  bool reused = false;         // read from `file` rather than computed
  SceneNbvCurves curves;
};
std::vector<NbvSceneRun> run_nbv_benchmark(const std::filesystem::path& data, const std::string& scenes,
                                           const std::filesystem::path& work, const NbvBenchmarkConfig& config,
                                           const std::function<void(const NbvSceneRun&)>& on_scene = {});

// results.json's "nbv" section: curves[strategy][bin] = [{views, completeness_pct, mean_distance_mm,
// outlier_pct, detection_pct, detection_matched, detection_instances}] (random: mean over seeds,
// with "_sd" spreads), all_views[bin], per-scene rows; bins full, low, total (means over the scenes
// of the bin). detection_pct = 100 x matched / instances, both summed over the scenes of the bin
// before dividing (random: per seed, then the mean and spread over seeds); null when a scene of the
// bin has no detection at that point (or no instance counts).
nlohmann::json nbv_results_json(const std::vector<SceneNbvCurves>& scenes, const NbvBenchmarkConfig& config);

}  // namespace binfuse::eval
