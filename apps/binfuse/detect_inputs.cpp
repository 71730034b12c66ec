#include "detect_inputs.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <chrono>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/ply.h"

namespace binfuse::cli {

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
                       const pose::PpfModelConfig& config, const std::filesystem::path& cache) {
  require(std::isfinite(scale_to_mm) && scale_to_mm > 0.0, "the model scale must be positive", "--model-scale",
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
  out.ppf = is_mesh ? pose::train_ppf_model(mesh, config, model_file.string())
                    : pose::train_ppf_model(cloud, config, model_file.string());
  out.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.ppf.source_hash = hash;
  if (!cache.empty()) pose::save_ppf_model(cache, out.ppf);
  return out;
}

PointCloud cloud_from_ply(const std::filesystem::path& path) {
  const Mesh mesh = io::read_ply_mesh(path);
  PointCloud cloud;
  cloud.points = mesh.vertices;
  if (mesh.normals.size() == mesh.vertices.size()) cloud.normals = mesh.normals;
  return cloud;
}

PointCloud cloud_from_view(const io::RobiScene& scene, size_t view, bool gt_depth) {
  require(view < scene.views.size(), "view index out of range", "--view", "pick a view from Ensenso/list.txt");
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

}  // namespace binfuse::cli
