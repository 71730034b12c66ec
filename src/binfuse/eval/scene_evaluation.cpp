#include "binfuse/eval/scene_evaluation.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <chrono>
#include <numeric>
#include <optional>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/json_util.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/observation_cache.h"
#include "binfuse/io/ply.h"
#include "binfuse/io/sim_scene_file.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::eval {

namespace {

nlohmann::json sim_scene_json(const io::RobiScene& scene) {
  const auto path = io::sim_scene_file(scene.scene_dir);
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
  if (const auto c = io::optional_string(sim, {"part", "category"}, io::sim_scene_file(scene.scene_dir).string(),
                                         io::kResimulateFix))
    return category_key(*c);
  const std::string& n = scene.object_name;
  if (n == "Zigzag") return "large_size";
  if (n == "DIN_connector" || n == "DSub_connector") return "complex_shape";
  if (n == "Chrome_screw" || n == "Gear" || n == "Eye_bolt" || n == "Tube_fitting") return "high_gloss";
  return "other";
}

std::string bin_of(const io::RobiScene& scene) {
  return io::optional_string(sim_scene_json(scene), {"bin"}, io::sim_scene_file(scene.scene_dir).string(),
                             io::kResimulateFix)
      .value_or("unknown");
}

nlohmann::json SceneEvaluation::to_json() const {
  nlohmann::json m = nlohmann::json::object();
  for (const auto& r : methods) {
    nlohmann::json j = r.metrics.to_json();
    j["fuse_seconds"] = r.fuse_seconds;
    j["integrate_seconds"] = r.integrate_seconds;
    j["extract_seconds"] = r.extract_seconds;
    j["vertices"] = r.vertices;
    j["triangles"] = r.triangles;
    if (!r.convergence.empty()) j["convergence"] = eval::to_json(r.convergence);
    m[r.method] = j;
  }
  return {{"scene", scene},          {"object", object}, {"category", category}, {"bin", bin},
          {"truth", truth_source},   {"views", views},   {"truth_samples", truth_samples},
          {"truth_samples_drawn", truth_samples_drawn}, {"observation_seconds", observation_seconds},
          {"methods", m}};
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One fused volume; TSDF and TSDF w/ W_thr mesh the same volume with two weight gates.
struct Volume {
  std::unique_ptr<fusion::SceneFusion> fusion;
  bool psdf = false;
  double integrate_seconds = 0.0;
};

struct MethodRun {
  fusion::FusionMethod method = fusion::FusionMethod::Tsdf;
  size_t volume = 0;
  std::optional<ConvergenceTracker> tracker;
};

// Points the (possibly shared) volume's surface gate at this method's.
void select_gate(fusion::SceneFusion& f, const fusion::MethodConfig& c, fusion::FusionMethod method) {
  if (method == fusion::FusionMethod::Tsdf) f.set_weight_gate(1.0);
  if (method == fusion::FusionMethod::TsdfWthr) f.set_weight_gate(c.tsdf.weight_threshold);
}

}  // namespace

SceneEvaluation evaluate_scene(const io::RobiScene& scene, const SceneEvaluationConfig& config) {
  require(!config.methods.empty(), "no fusion method given", "methods", "use e.g. tsdf,tsdf-wthr,psdf");
  const std::vector<size_t> views = all_views(scene, config.views);
  const TruthSurface truth = load_truth(scene, views, config.truth);
  SceneEvaluation e = describe(scene, truth, views.size());
  const auto sequence = io::make_depth_sequence(scene);
  const float band = static_cast<float>(config.convergence_band_mm > 0.0 ? config.convergence_band_mm
                                                                         : config.fusion.grid.voxel_size_mm);
  // One pass over the views: each view's observation (for PSDF: confidence, inlier probability
  // and sigma) is computed once and integrated into every volume.
  std::vector<Volume> volumes;
  std::vector<MethodRun> runs;
  // Every method's volume has the same grid, so the exact distances of its voxels are shared.
  const auto exact = std::make_shared<ExactVoxelDistances>(
      [&truth, band](const Eigen::Vector3f& p) { return truth.surface->signed_distance(p, 2 * band); },
      config.fusion.grid);
  std::map<fusion::FusionMethod, size_t> volume_of;
  for (const fusion::FusionMethod method : config.methods) {
    fusion::MethodConfig mc = config.fusion;
    mc.method = method;
    const fusion::FusionMethod key = mc.volume_method();
    if (!volume_of.count(key)) {
      fusion::SceneFusionInputs inputs;
      inputs.sequence = sequence.get();
      inputs.robi = &scene;
      volume_of[key] = volumes.size();
      volumes.push_back({fusion::make_scene_fusion(mc, inputs), mc.is_psdf(), 0.0});
    }
    MethodRun run;
    run.method = method;
    run.volume = volume_of[key];
    if (config.convergence_every > 0)
      run.tracker.emplace(exact, band);
    runs.push_back(std::move(run));
  }
  const bool any_psdf = std::any_of(volumes.begin(), volumes.end(), [](const Volume& v) { return v.psdf; });
  const stereo::InlierModel model = !any_psdf                           ? stereo::InlierModel{}
                                    : config.fusion.inlier_model.empty() ? stereo::InlierModel::builtin_default()
                                                                         : stereo::InlierModel::load(config.fusion.inlier_model);
  std::optional<fusion::ObservationCache> cache;
  if (any_psdf && !config.observation_cache.empty()) cache.emplace(config.observation_cache);

  for (size_t k = 0; k < views.size(); ++k) {
    auto t0 = std::chrono::steady_clock::now();
    fusion::Observation obs;
    if (any_psdf) {
      obs = cache ? cache->get(scene, views[k], model) : fusion::build_observation(scene, views[k], model);
    } else {
      io::DepthFrame frame = sequence->load(views[k]);
      obs.name = frame.name;
      obs.depth_mm = std::move(frame.depth_mm);
      obs.camera = sequence->camera();
      obs.T_world_camera = frame.T_world_camera;
    }
    e.observation_seconds += seconds_since(t0);
    for (auto& v : volumes) {
      t0 = std::chrono::steady_clock::now();
      v.fusion->integrate(obs);
      v.integrate_seconds += seconds_since(t0);
    }
    if ((config.convergence_every > 0 && (k + 1) % config.convergence_every == 0) || k + 1 == views.size()) {
      for (auto& r : runs) {
        if (!r.tracker) continue;
        fusion::SceneFusion& f = *volumes[r.volume].fusion;
        select_gate(f, config.fusion, r.method);
        r.tracker->measure(f, k + 1);
      }
    }
  }
  for (auto& run : runs) {
    const Volume& v = volumes[run.volume];
    MethodEvaluation r;
    r.method = fusion::to_string(run.method);
    const auto t0 = std::chrono::steady_clock::now();
    select_gate(*v.fusion, config.fusion, run.method);
    const Mesh mesh = v.fusion->extract_mesh();
    r.extract_seconds = seconds_since(t0);
    r.integrate_seconds = v.integrate_seconds;
    // What fusing this method alone costs: its observations (PSDF) or the depth maps, the
    // integration into its volume and the meshing.
    r.fuse_seconds = (v.psdf || !any_psdf ? e.observation_seconds : 0.0) + r.integrate_seconds + r.extract_seconds;
    r.vertices = mesh.num_vertices();
    r.triangles = mesh.num_triangles();
    if (run.tracker) r.convergence = run.tracker->curve();
    if (!config.mesh_dir.empty()) io::write_ply(config.mesh_dir / (r.method + ".ply"), mesh);
    if (mesh.empty()) {
      r.metrics = empty_surface_metrics(truth);
      r.metrics.warnings.push_back(r.method + " gave an empty mesh");
      spdlog::warn("{}", r.metrics.warnings.back());  // logged once, as evaluate_surface's warnings are
    } else {
      r.metrics = evaluate_surface(mesh, truth, config.metrics, r.method);
    }
    e.methods.push_back(std::move(r));
  }
  return e;
}

namespace {

MethodEvaluation evaluate_named_mesh(const Mesh& mesh, const std::string& name, const TruthSurface& truth,
                                     const SurfaceMetricsConfig& metrics) {
  MethodEvaluation r;
  r.method = name;
  r.vertices = mesh.num_vertices();
  r.triangles = mesh.num_triangles();
  r.metrics = evaluate_surface(mesh, truth, metrics, name);
  return r;
}

}  // namespace

SceneEvaluation evaluate_mesh(const io::RobiScene& scene, const Mesh& mesh, const std::string& name,
                              const std::vector<size_t>& views, const TruthConfig& truth_config,
                              const SurfaceMetricsConfig& metrics) {
  const std::vector<size_t> v = all_views(scene, views);
  const TruthSurface truth = load_truth(scene, v, truth_config);
  SceneEvaluation e = describe(scene, truth, v.size());
  e.methods.push_back(evaluate_named_mesh(mesh, name, truth, metrics));
  return e;
}

SceneEvaluation evaluate_mesh_files(const io::RobiScene& scene, const std::vector<std::filesystem::path>& files,
                                    const std::vector<size_t>& views, const TruthConfig& truth_config,
                                    const SurfaceMetricsConfig& metrics) {
  require(!files.empty(), "no mesh to evaluate", "--mesh", "give one or more PLY files, e.g. --mesh a.ply,b.ply");
  std::map<std::string, size_t> stems;
  for (const auto& f : files) ++stems[f.stem().string()];
  for (size_t i = 0; i < files.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      require(files[i] != files[j], "the mesh is given twice", files[i].string(),
              "name each mesh once (the results are keyed by name)");
  // A missing file fails before the truth is drawn (minutes of visibility tests), not after it.
  for (const auto& f : files)
    require(std::filesystem::is_regular_file(f), "there is no such mesh file", f.string(),
            "check the path (a PLY mesh, mm, world frame)");
  const std::vector<size_t> v = all_views(scene, views);
  const TruthSurface truth = load_truth(scene, v, truth_config);
  SceneEvaluation e = describe(scene, truth, v.size());
  for (const auto& f : files) {
    const std::string name = stems[f.stem().string()] > 1 ? f.string() : f.stem().string();
    e.methods.push_back(evaluate_named_mesh(io::read_ply_mesh(f), name, truth, metrics));
  }
  return e;
}

}  // namespace binfuse::eval
