// Fuse one scene with several methods and evaluate each against the ground truth (SPEC §9): the
// engine behind `binfuse eval --methods` and the reconstruction benchmark.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/eval/convergence.h"
#include "binfuse/eval/surface_metrics.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/fusion/scene_fusion.h"

namespace binfuse::eval {

// The paper's object categories (SPEC §9): Large Size (Zigzag), Complex Shape (DIN, D-Sub), High
// Gloss (the other parts). Simulated scenes record it in Sim/scene.json; otherwise it follows from
// the object name (unknown objects: "other").
std::string category_of(const io::RobiScene& scene);
// "Large Size" / "large_size" / "large size" -> "large_size" (the keys of Table 1).
std::string category_key(const std::string& name);
// "full" or "low" from Sim/scene.json; "unknown" for real scenes.
std::string bin_of(const io::RobiScene& scene);

struct SceneEvaluationConfig {
  std::vector<fusion::FusionMethod> methods = {fusion::FusionMethod::Tsdf, fusion::FusionMethod::TsdfWthr,
                                               fusion::FusionMethod::Psdf};
  fusion::MethodConfig fusion;       // every setting but `method`, which is taken from `methods`
  std::vector<size_t> views;         // indices into the scene's views; empty = all
  TruthConfig truth;
  SurfaceMetricsConfig metrics;
  // > 0: the convergence curve (Fig. 8) after every this many views and after the last one.
  size_t convergence_every = 0;
  // Half-width of the band of voxels the curve averages over, mm; 0 = one voxel. Far from the
  // surface the projective distance of oblique rays exceeds the Euclidean one (on average twice on
  // a sphere), which no number of views removes, so a band of one voxel, the voxels that place the
  // zero crossing, shows the convergence best.
  double convergence_band_mm = 0.0;
  std::filesystem::path mesh_dir;           // when set: <mesh_dir>/<method>.ply is written
  std::filesystem::path observation_cache;  // PSDF per-view cache folder (empty: none)
};

struct MethodEvaluation {
  std::string method;
  SurfaceMetrics metrics;
  std::vector<ConvergencePoint> convergence;
  // fuse_seconds: what fusing this method alone costs (observations or depth reading +
  // integration + meshing); when PSDF methods run too, TSDF's excludes the shared reading.
  double fuse_seconds = 0.0, integrate_seconds = 0.0, extract_seconds = 0.0;
  size_t vertices = 0, triangles = 0;
};

struct SceneEvaluation {
  std::string scene;     // <Object>/Scene_<n>
  std::string object, category, bin, truth_source;
  size_t views = 0, truth_samples = 0, truth_samples_drawn = 0;
  double observation_seconds = 0.0;  // building the views' observations, once for all methods
  std::vector<MethodEvaluation> methods;
  nlohmann::json to_json() const;
};

// One pass over the views: each observation is built once and integrated into every method's
// volume (TSDF and TSDF w/ W_thr share one); each step is parallel inside. Throws binfuse::Error for a scene
// without ground truth or a bad setting.
SceneEvaluation evaluate_scene(const io::RobiScene& scene, const SceneEvaluationConfig& config);

// Evaluates a given mesh (one "method" named after the file's stem).
SceneEvaluation evaluate_mesh(const io::RobiScene& scene, const Mesh& mesh, const std::string& name,
                              const std::vector<size_t>& views, const TruthConfig& truth_config = {},
                              const SurfaceMetricsConfig& metrics = {});

// Evaluates several PLY meshes of one scene against one truth (drawn once: the visibility test is
// most of an evaluation's time), read one at a time; each is a "method" named after its file's
// stem, or the path as given where two stems are equal. A missing file is refused before the truth
// is drawn (binfuse::Error naming it); a broken one when its turn comes (read_ply_mesh's error).
SceneEvaluation evaluate_mesh_files(const io::RobiScene& scene, const std::vector<std::filesystem::path>& files,
                                    const std::vector<size_t>& views, const TruthConfig& truth_config = {},
                                    const SurfaceMetricsConfig& metrics = {});

}  // namespace binfuse::eval
