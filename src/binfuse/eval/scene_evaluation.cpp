#include "binfuse/eval/scene_evaluation.h"

#include <cctype>
#include <chrono>
#include <limits>
#include <numeric>
#include <optional>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"

namespace binfuse::eval {

namespace {

nlohmann::json sim_scene_json(const io::RobiScene& scene) {
  const auto path = scene.scene_dir / "Sim" / "scene.json";
  return std::filesystem::exists(path) ? io::read_json_file(path) : nlohmann::json::object();
}

std::vector<size_t> all_views(const io::RobiScene& scene, const std::vector<size_t>& views) {
  if (!views.empty()) return views;
  std::vector<size_t> v(scene.views.size());
  std::iota(v.begin(), v.end(), size_t{0});
  return v;
}

SceneEvaluation describe(const io::RobiScene& scene, const TruthSurface& truth, size_t views) {
  SceneEvaluation e;
  e.scene = scene.object_name + "/" + scene.scene_dir.filename().string();
  e.object = scene.object_name;
  e.category = category_of(scene);
  e.bin = bin_of(scene);
  e.truth_source = truth.source;
  e.views = views;
  e.truth_samples = truth.samples.size();
  e.truth_samples_drawn = truth.samples_drawn;
  return e;
}

}  // namespace

std::string category_key(const std::string& name) {
  std::string key;
  for (char c : name) key += c == ' ' || c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

std::string category_of(const io::RobiScene& scene) {
  const nlohmann::json sim = sim_scene_json(scene);
  if (sim.contains("part") && sim["part"].contains("category"))
    return category_key(sim["part"]["category"].get<std::string>());
  const std::string& n = scene.object_name;
  if (n == "Zigzag") return "large_size";
  if (n == "DIN_connector" || n == "DSub_connector") return "complex_shape";
  if (n == "Chrome_screw" || n == "Gear" || n == "Eye_bolt" || n == "Tube_fitting") return "high_gloss";
  return "other";
}

std::string bin_of(const io::RobiScene& scene) {
  const nlohmann::json sim = sim_scene_json(scene);
  return sim.value("bin", std::string("unknown"));
}

nlohmann::json SceneEvaluation::to_json() const {
  nlohmann::json m = nlohmann::json::object();
  for (const auto& r : methods) {
    nlohmann::json j = r.metrics.to_json();
    j["fuse_seconds"] = r.fuse_seconds;
    j["vertices"] = r.vertices;
    j["triangles"] = r.triangles;
    if (!r.convergence.empty()) j["convergence"] = eval::to_json(r.convergence);
    m[r.method] = j;
  }
  return {{"scene", scene},          {"object", object}, {"category", category}, {"bin", bin},
          {"truth", truth_source},   {"views", views},   {"truth_samples", truth_samples},
          {"truth_samples_drawn", truth_samples_drawn}, {"methods", m}};
}

SceneEvaluation evaluate_scene(const io::RobiScene& scene, const SceneEvaluationConfig& config) {
  require(!config.methods.empty(), "no fusion method given", "--methods", "use e.g. tsdf,tsdf-wthr,psdf");
  const std::vector<size_t> views = all_views(scene, config.views);
  const TruthSurface truth = load_truth(scene, views, config.truth);
  SceneEvaluation e = describe(scene, truth, views.size());
  const auto sequence = io::open_depth_sequence(scene.scene_dir);
  const float band = static_cast<float>(config.convergence_band_mm > 0.0 ? config.convergence_band_mm
                                                                         : config.fusion.grid.voxel_size_mm);
  for (const std::string& method : config.methods) {
    fusion::MethodConfig mc = config.fusion;
    mc.method = method;
    fusion::SceneFusionInputs inputs;
    inputs.sequence = sequence.get();
    inputs.robi = &scene;
    inputs.observation_cache = config.observation_cache;
    const auto start = std::chrono::steady_clock::now();
    const auto fusion = fusion::make_scene_fusion(mc, inputs);
    MethodEvaluation r;
    r.method = method;
    std::optional<ConvergenceTracker> tracker;
    if (config.convergence_every > 0)
      tracker.emplace([&truth, band](const Eigen::Vector3f& p) { return truth.surface->signed_distance(p, 2 * band); },
                      band);
    double tracking_seconds = 0.0;
    for (size_t k = 0; k < views.size(); ++k) {
      fusion->integrate(views[k]);
      if (tracker && ((k + 1) % config.convergence_every == 0 || k + 1 == views.size())) {
        const auto t0 = std::chrono::steady_clock::now();
        tracker->measure(*fusion, k + 1);
        tracking_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    }
    const Mesh mesh = fusion->extract_mesh();
    r.fuse_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - tracking_seconds;
    r.vertices = mesh.num_vertices();
    r.triangles = mesh.num_triangles();
    if (tracker) r.convergence = tracker->curve();
    if (!config.mesh_dir.empty()) io::write_ply(config.mesh_dir / (method + ".ply"), mesh);
    if (mesh.empty()) {
      r.metrics.truth_samples = truth.samples.size();
      r.metrics.mean_distance_mm = std::numeric_limits<double>::quiet_NaN();
      r.metrics.warnings.push_back(method + " gave an empty mesh");
    } else {
      r.metrics = evaluate_surface(mesh, truth, config.metrics, method);
    }
    e.methods.push_back(std::move(r));
  }
  return e;
}

SceneEvaluation evaluate_mesh(const io::RobiScene& scene, const Mesh& mesh, const std::string& name,
                              const std::vector<size_t>& views, const TruthConfig& truth_config,
                              const SurfaceMetricsConfig& metrics) {
  const std::vector<size_t> v = all_views(scene, views);
  const TruthSurface truth = load_truth(scene, v, truth_config);
  SceneEvaluation e = describe(scene, truth, v.size());
  MethodEvaluation r;
  r.method = name;
  r.vertices = mesh.num_vertices();
  r.triangles = mesh.num_triangles();
  r.metrics = evaluate_surface(mesh, truth, metrics, name);
  e.methods.push_back(std::move(r));
  return e;
}

}  // namespace binfuse::eval
