#include "binfuse/eval/detection_inputs.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"

namespace binfuse::eval {

namespace {

uint64_t fingerprint(const std::string& bytes, double scale, const pose::PpfModelConfig& c) {
  uint64_t h = fnv1a(bytes.data(), bytes.size());
  const double values[] = {scale, c.sampling_ratio, static_cast<double>(c.angle_bins), c.normal_cluster_deg,
                           c.mesh_oversampling, static_cast<double>(c.model_normal_neighbours),
                           c.icp_sampling_ratio, c.skip_coplanar_pairs ? 1.0 : 0.0, c.max_pair_normal_angle_deg,
                           static_cast<double>(pose::kPpfModelFileVersion)};
  h = fnv1a(reinterpret_cast<const char*>(values), sizeof(values), h);
  return h == 0 ? 1 : h;
}

}  // namespace

LoadedModel load_model(const std::filesystem::path& model_file, double scale_to_mm,
                       const pose::PpfModelConfig& config, const std::filesystem::path& cache,
                       const std::string& config_where) {
  require(std::isfinite(scale_to_mm) && scale_to_mm > 0.0, "the model scale must be positive", "scale_to_mm",
          "use 1 for mm, 1000 for a model in metres");
  LoadedModel out;
  if (model_file.extension() == ".ppf") {
    out.ppf = pose::load_ppf_model(model_file);
    out.vertices = out.ppf.icp_points;
    out.from_cache = true;
    return out;
  }
  const std::string bytes = io::read_file_bytes(model_file, "model file");
  const uint64_t hash = fingerprint(bytes, scale_to_mm, config);
  Mesh mesh;
  PointCloud cloud;
  bool is_mesh = true;
  if (model_file.extension() == ".ply" || model_file.extension() == ".PLY") {
    mesh = io::read_ply_mesh(model_file);
    is_mesh = !mesh.triangles.empty();
    if (!is_mesh) {
      cloud.points = mesh.vertices;
      cloud.normals = mesh.normals;
    }
  } else {
    io::CadImportOptions o;
    mesh = io::import_cad(model_file, o);
  }
  auto scale_all = [scale_to_mm](std::vector<Eigen::Vector3f>& pts) {
    for (auto& p : pts) p *= static_cast<float>(scale_to_mm);
  };
  scale_all(mesh.vertices);
  scale_all(cloud.points);
  out.vertices = is_mesh ? mesh.vertices : cloud.points;
  if (!cache.empty() && std::filesystem::exists(cache)) {
    try {
      pose::PpfModel cached = pose::load_ppf_model(cache);
      if (cached.source_hash == hash) {
        out.ppf = std::move(cached);
        out.from_cache = true;
        return out;
      }
      spdlog::info("{}: trained for another model or settings, retraining", cache.string());
    } catch (const Error& e) {
      spdlog::warn("ignoring the model cache: {}", e.what());
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  out.ppf = is_mesh ? pose::train_ppf_model(mesh, config, model_file.string(), config_where)
                    : pose::train_ppf_model(cloud, config, model_file.string(), config_where);
  out.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.ppf.source_hash = hash;
  if (!cache.empty()) pose::save_ppf_model(cache, out.ppf);
  return out;
}

PointCloud cloud_from_ply(const std::filesystem::path& path) { return cloud_from_mesh(io::read_ply_mesh(path)); }

PointCloud cloud_from_mesh(const Mesh& mesh) {
  PointCloud cloud;
  cloud.points = mesh.vertices;
  if (mesh.normals.size() == mesh.vertices.size()) cloud.normals = mesh.normals;
  return cloud;
}

PointCloud cloud_from_view(const io::RobiScene& scene, size_t view, bool gt_depth) {
  require(view < scene.views.size(), "view index out of range", "view", "pick a view from Ensenso/list.txt");
  const DepthImage depth = gt_depth ? scene.load_gt_depth(view) : scene.load_depth(view);
  const geometry::OrganisedCloud oc = geometry::organised_cloud_from_depth(depth, scene.rig.left);
  const Pose& T = scene.views[view].T_world_camera;
  PointCloud cloud;
  cloud.points.reserve(oc.valid_count());
  for (size_t i = 0; i < oc.points.size(); ++i)
    if (oc.valid[i]) cloud.points.push_back((T * oc.points[i].cast<double>()).cast<float>());
  return cloud;
}

bool warn_on_unit_mismatch(double model_diameter_mm, const PointCloud& scene, const std::string& model_name) {
  if (scene.empty()) return false;
  Eigen::AlignedBox3f box;
  for (const auto& p : scene.points)
    if (p.allFinite()) box.extend(p);
  const double extent = box.isEmpty() ? 0.0 : static_cast<double>(box.diagonal().norm());
  if (model_diameter_mm < 1.0 && extent > 100.0 * model_diameter_mm) {
    spdlog::warn("the model {} has a diameter of {:.4g} mm but the scene spans {:.4g} mm: the model looks "
                 "like it is in metres; pass --model-scale 1000", model_name, model_diameter_mm, extent);
    return true;
  }
  return false;
}

DetectionTruth read_detection_truth(const io::RobiScene& scene, std::optional<size_t> view) {
  const auto gt_file = scene.scene_dir / "GT_world2obj.json";
  require(std::filesystem::exists(gt_file) && !scene.objects.empty(), "no ground-truth poses (GT_world2obj.json)",
          scene.scene_dir.string(), "pass --truth a ROBI scene folder with GT_world2obj.json");
  DetectionTruth t;
  t.source = scene.scene_dir;
  t.kind = error_kind_of(scene);
  const size_t v = view ? *view : top_centre_view_index(scene);
  t.view = scene.views[v].name;
  const auto visibility = scene.scene_dir / "Sim" / "visibility.json";
  if (std::filesystem::exists(visibility) && io::read_json_file(visibility).contains(t.view)) {
    t.instances = read_ground_truth_instances(scene, t.view);
    t.visibility_known = true;
  } else {
    for (const auto& [name, T] : scene.objects) t.instances.push_back({name, T, 1.0});
  }
  return t;
}

nlohmann::json stats_json(const pose::PpfStats& s) {
  return {{"input_points", s.input_points}, {"cropped_points", s.cropped_points}, {"scene_points", s.scene_points},
          {"reference_points", s.reference_points}, {"pairs", s.pairs}, {"voted_poses", s.voted_poses},
          {"clusters", s.clusters}, {"normals_estimated", s.normals_estimated},
          {"preprocess_s", s.preprocess_s}, {"voting_s", s.voting_s}, {"clustering_s", s.clustering_s},
          {"icp_s", s.icp_s}};
}

nlohmann::json hypotheses_json(const std::vector<pose::PoseHypothesis>& hypotheses, const Pose& T_world_camera) {
  nlohmann::json hyps = nlohmann::json::array();
  const Pose T_camera_world = T_world_camera.inverse();
  for (size_t k = 0; k < hypotheses.size(); ++k) {
    const auto& h = hypotheses[k];
    nlohmann::json j = {{"rank", k + 1}, {"score", h.score}, {"votes", h.votes}, {"cluster_size", h.cluster_size},
                        {"T_world_object", io::pose_to_json(h.T_scene_model)},
                        {"T_camera_object", io::pose_to_json(T_camera_world * h.T_scene_model)},
                        {"T_world_object_unrefined", io::pose_to_json(h.T_unrefined)}};
    if (h.refined)
      j["icp"] = {{"iterations", h.icp.iterations}, {"converged", h.icp.converged}, {"rmse_mm", h.icp.rmse_mm},
                  {"inlier_fraction", h.icp.inlier_fraction}};
    hyps.push_back(j);
  }
  return hyps;
}

std::vector<HypothesisLabel> label_hypotheses(const std::vector<ScoredPose>& hypotheses, const DetectionTruth& truth,
                                              const pose::PoseErrorMetric& metric, double diameter_mm,
                                              const DetectionProtocolConfig& protocol) {
  // Every instance is a candidate (visibility only decides what the detection rate counts), so
  // the protocol's matching runs with visibility threshold 0. It ranks by score as the
  // hypotheses already are and labels the first min(#hypotheses, #instances); the others
  // find every instance taken.
  DetectionProtocolConfig all = protocol;
  all.visibility_threshold = 0.0;
  const SceneMatch m = match_detections(hypotheses, truth.instances, metric, truth.kind, diameter_mm, all);
  std::vector<size_t> order(hypotheses.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return hypotheses[a].score > hypotheses[b].score; });
  std::vector<HypothesisLabel> labels(hypotheses.size());
  for (size_t r = 0; r < order.size(); ++r) {
    HypothesisLabel& l = labels[order[r]];
    const Pose& T = hypotheses[order[r]].T_world_object;
    const int taken = r < m.matched_instance.size() ? m.matched_instance[r] : -1;
    if (taken >= 0) {
      l.correct = true;
      l.gt_instance = static_cast<size_t>(taken);
      l.error_mm = metric.error(truth.kind, T, truth.instances[static_cast<size_t>(taken)].T_world_object);
    } else {
      for (const auto& g : truth.instances) l.error_mm = std::min(l.error_mm, metric.error(truth.kind, T, g.T_world_object));
    }
  }
  return labels;
}

void write_truth_labels(nlohmann::json& out, const std::vector<HypothesisLabel>& labels, const DetectionTruth& truth,
                        double diameter_mm, const DetectionProtocolConfig& protocol) {
  nlohmann::json& hyps = out["hypotheses"];
  require(hyps.size() == labels.size(), "the labels do not match the hypotheses", "hypotheses",
          "label the hypotheses that were written");
  for (size_t k = 0; k < labels.size(); ++k) {
    nlohmann::json& h = hyps[k];
    h["correct"] = labels[k].correct;
    h["error_mm"] = labels[k].error_mm;
    h["gt_instance"] = labels[k].gt_instance ? nlohmann::json(*labels[k].gt_instance) : nlohmann::json(nullptr);
  }
  nlohmann::json poses = nlohmann::json::array();
  int visible = 0;
  for (const auto& g : truth.instances) {
    const bool v = g.visib_fract >= protocol.visibility_threshold;
    visible += v;
    poses.push_back({{"name", g.name}, {"T_world_object", io::pose_to_json(g.T_world_object)}, {"visible", v},
                     {"visib_fract", truth.visibility_known ? nlohmann::json(g.visib_fract) : nlohmann::json(nullptr)}});
  }
  out["truth"] = truth.source.string();
  out["instances"] = {{"total", truth.instances.size()},
                      {"visible", truth.visibility_known ? nlohmann::json(visible) : nlohmann::json(nullptr)},
                      {"visibility_threshold", protocol.visibility_threshold},
                      {"view", truth.view}};
  out["truth_poses"] = poses;
  out["error_metric"] = error_metric_name(truth.kind);
  out["correct_below_mm"] = protocol.correct_ratio * diameter_mm;
}

void add_truth_labels(nlohmann::json& out, const DetectionTruth& truth, const pose::PoseErrorMetric& metric,
                      double diameter_mm, const DetectionProtocolConfig& protocol) {
  std::vector<ScoredPose> scored;
  for (const auto& h : out["hypotheses"])
    scored.push_back({io::pose_from_json(h["T_world_object"], "hypothesis"), h["score"].get<double>()});
  write_truth_labels(out, label_hypotheses(scored, truth, metric, diameter_mm, protocol), truth, diameter_mm, protocol);
}

const char* error_metric_name(pose::PoseErrorKind kind) { return kind == pose::PoseErrorKind::add ? "ADD" : "ADD-S"; }

}  // namespace binfuse::eval
