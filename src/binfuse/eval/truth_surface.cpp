#include "binfuse/eval/truth_surface.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/eval/sensor_visibility.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/sim_scene_file.h"
#include "binfuse/sim/renderer.h"
#include "binfuse/sim/sim_writer.h"

namespace binfuse::eval {

const char* to_string(TruthVisibility v) { return v == TruthVisibility::left ? "left" : "sensor"; }

TruthVisibility truth_visibility_from_string(const std::string& name, const std::string& where) {
  if (name == "left") return TruthVisibility::left;
  require(name == "sensor", "unknown truth visibility rule '" + name + "'", where,
          "use sensor (left camera, right camera and projector; SPEC §9) or left (left camera only)");
  return TruthVisibility::sensor;
}

void TruthConfig::validate() const {
  auto positive = [](double v, const std::string& name, const std::string& hint) {
    require(std::isfinite(v) && v > 0.0, name + " must be a positive number, got " + std::to_string(v), name, hint);
  };
  require(std::isfinite(sample_spacing_mm) && sample_spacing_mm > 0.0,
          "the truth sample spacing must be a positive number of mm, got " + std::to_string(sample_spacing_mm),
          "sample_spacing_mm", "use 0.25 (SPEC §9) or 0.5 for quick checks");
  require(std::isfinite(seen_tolerance_mm) && seen_tolerance_mm >= 0.0, "seen_tolerance_mm must be >= 0",
          "seen_tolerance_mm", "the default 0.5 suits any scale");
  positive(gt_voxel_size_mm, "gt_voxel_size_mm", "use 0.5");
  positive(gt_truncation_mm, "gt_truncation_mm", "use 2");
  positive(object_band_mm, "object_band_mm", "use 3");
  require(visibility == TruthVisibility::left || visibility == TruthVisibility::sensor,
          "visibility must be left or sensor", "visibility", "use TruthVisibility::sensor (SPEC §9)");
  require(std::isfinite(ray_offset_mm) && ray_offset_mm >= 0.0 && ray_offset_mm < 1.0,
          "ray_offset_mm must be in [0, 1) mm, got " + std::to_string(ray_offset_mm), "ray_offset_mm",
          "use 0.01 (far below any part's thickness, far above float rounding at bin coordinates)");
}

namespace {

double uniform01(uint64_t& state) {
  state = splitmix64(state);
  return static_cast<double>(state >> 11) * 0x1.0p-53;
}

void append_mesh(Mesh& into, std::vector<int32_t>& labels, const Mesh& part, const Pose& T, int32_t label) {
  const auto base = static_cast<uint32_t>(into.vertices.size());
  for (const auto& v : part.vertices) into.vertices.push_back((T * v.cast<double>()).cast<float>());
  for (const auto& t : part.triangles) {
    into.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    labels.push_back(label);
  }
}

Mesh load_object_model(const io::RobiScene& scene) {
  const auto path = scene.object_model_path();
  require(std::filesystem::exists(path), "the object model is missing", path.string(),
          "put the part's STL into <root>/Object_models/ (the simulator writes it)");
  return io::import_cad(path);
}

// Where the right camera and the projector sit relative to the left camera (see
// TruthConfig::visibility). T_left_right is per view (from the view's right-image pose when it
// has one).
}  // namespace

SensorPoses sensor_poses(const io::RobiScene& scene, const nlohmann::json& sim) {
  SensorPoses s;
  size_t from_files = 0;
  const Pose rig_right = sim::right_camera_pose(scene.rig, Pose::Identity());
  for (const auto& v : scene.views) {
    if (v.T_world_right) ++from_files;
    s.T_left_right.push_back(v.T_world_right ? Pose(v.T_world_camera.inverse() * *v.T_world_right) : rig_right);
  }
  s.source = from_files == scene.views.size() ? "right camera: the right images' cam_pose relative to the left"
             : from_files == 0                ? "right camera: the rig's baseline along x"
                                              : "right camera: the right images' cam_pose where present, else the baseline";
  if (sim.contains("T_left_projector")) {
    s.T_left_projector = io::pose_from_json(sim["T_left_projector"], io::sim_scene_file(scene.scene_dir).string() +
                                                                         " T_left_projector");
    s.source += "; projector: Sim/scene.json T_left_projector";
  } else {
    s.T_left_projector = sim::projector_pose(scene.rig, Pose::Identity());
    s.source += "; projector: the simulator's convention (half the baseline along x)";
  }
  return s;
}

namespace {

// Marks the samples that the left camera sees in one view (see TruthConfig::seen_tolerance_mm):
// seen[i] = 1 for the samples still pending (not yet observed in an earlier view) that pass.
void left_camera_test(const io::RobiScene& scene, const std::string& name, const Pose& T_world_camera,
                      const TruthConfig& config, const TruthSurface& truth, const std::vector<uint8_t>& pending,
                      std::vector<uint8_t>& seen) {
  const Camera& cam = scene.rig.left;
  const DepthImage depth = sim::read_sim_exact_depth(scene.scene_dir, name, scene.rig.depth_unit_mm);
  const LabelImage mask = sim::read_sim_mask(scene.scene_dir, name);
  require(depth.cols == cam.width && depth.rows == cam.height && mask.size == depth.size,
          "Sim/Exact_Depth or Sim/Mask of view " + name + " does not match the camera size",
          scene.scene_dir.string(), "regenerate the scene with binfuse simulate");
  const Eigen::Matrix4f T_camera_world = T_world_camera.inverse().matrix().cast<float>();
  const size_t n = truth.samples.size();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      seen[i] = 0;
      if (!pending[i]) continue;
      const Eigen::Vector3f p = (T_camera_world * truth.samples[i].homogeneous()).head<3>();
      if (!(p.z() > 0.0f)) continue;
      const double u = cam.fx * p.x() / p.z() + cam.cx, w = cam.fy * p.y() / p.z() + cam.cy;
      const int x0 = static_cast<int>(std::lround(u)), y0 = static_cast<int>(std::lround(w));
      const float tol = static_cast<float>(config.seen_tolerance_mm + p.z() / cam.fx);
      bool ok = false;
      for (int dy = -1; dy <= 1 && !ok; ++dy)
        for (int dx = -1; dx <= 1 && !ok; ++dx) {
          const int x = x0 + dx, y = y0 + dy;
          if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
          const float z = depth(y, x);
          ok = mask(y, x) == truth.sample_labels[i] && z > 0.0f && std::abs(z - p.z()) <= tol;
        }
      if (ok) seen[i] = 1;
    }
  });
}

// Keeps the samples observed in at least one view under config.visibility. Per view: the left
// camera's test on the samples not yet observed, then (sensor rule) the right camera's and the
// projector's rays for those the left camera sees, so a sample costs rays only while unobserved.
void keep_seen_samples(const io::RobiScene& scene, const std::vector<size_t>& views, const nlohmann::json& sim,
                       const Mesh& scene_mesh, const std::vector<Eigen::Vector3f>& normals,
                       const TruthConfig& config, TruthSurface& truth) {
  const auto start = std::chrono::steady_clock::now();
  const size_t n = truth.samples.size();
  const bool sensor = config.visibility == TruthVisibility::sensor;
  // Per sample, whether some view passed each stage of the rule so far (the stages are nested, so
  // the counts are exact although an observed sample is not tested again): the left camera's
  // pixel test, then its exact ray, then the projector's, then the right camera's (= observed).
  std::vector<uint8_t> left_seen(n, 0), left_exact(n, 0), lit(n, 0), observed(n, 0), pending(n, 1), seen(n, 0);
  std::unique_ptr<OcclusionScene> occluders;
  SensorPoses poses;
  if (sensor) {
    occluders = std::make_unique<OcclusionScene>(scene_mesh);
    poses = sensor_poses(scene, sim);
    truth.sensor_poses_source = poses.source;
  }
  const std::string sim_file = io::sim_scene_file(scene.scene_dir).string();
  const nlohmann::json sim_views =
      sim.is_object() && sim.contains("views") ? sim["views"] : nlohmann::json::array();
  require(sim_views.is_array(), "the entry 'views' must be an array", sim_file, io::kResimulateFix);
  const LineOfSightConfig line_of_sight{config.ray_offset_mm};
  auto mark = [n](const std::vector<uint8_t>& pass, std::vector<uint8_t>& ever) {
    for (size_t i = 0; i < n; ++i)
      if (pass[i]) ever[i] = 1;
  };
  size_t rays = 0;
  for (size_t v : views) {
    const std::string& name = scene.views[v].name;
    // The exact depth is rendered from the true pose (recorded poses may carry calibration noise).
    Pose T_world_left = scene.views[v].T_world_camera;
    for (const auto& sv : sim_views)
      if (io::optional_string(sv, {"name"}, sim_file, io::kResimulateFix) == name &&
          sv.contains("T_world_left_true"))
        T_world_left = io::pose_from_json(sv["T_world_left_true"], "Sim/scene.json " + name);
    left_camera_test(scene, name, T_world_left, config, truth, pending, seen);
    mark(seen, left_seen);
    if (sensor) {
      // The same exact test for all three eyes. The left camera's ray also drops what its pixel test
      // lets through: surface up to a pixel behind an occluding edge and, within the depth
      // tolerance of a visible edge, faces turned away from the camera.
      const Eigen::Vector3d left_centre = T_world_left.translation();
      rays += keep_seen_by_eye(*occluders, truth.samples, normals, left_centre, Eye{T_world_left, &scene.rig.left},
                               line_of_sight, seen);
      mark(seen, left_exact);
      rays += keep_seen_by_eye(*occluders, truth.samples, normals, left_centre,
                               Eye{T_world_left * poses.T_left_projector, nullptr}, line_of_sight, seen);
      mark(seen, lit);
      rays += keep_seen_by_eye(*occluders, truth.samples, normals, left_centre,
                               Eye{T_world_left * poses.T_left_right[v], &scene.rig.right}, line_of_sight, seen);
    }
    for (size_t i = 0; i < n; ++i)
      if (seen[i]) observed[i] = 1, pending[i] = 0;
  }
  size_t out = 0;
  auto count = [](const std::vector<uint8_t>& f) { return static_cast<size_t>(std::count(f.begin(), f.end(), 1)); };
  truth.samples_seen_left = count(left_seen);
  truth.samples_seen_left_exact = sensor ? count(left_exact) : 0;
  truth.samples_lit = sensor ? count(lit) : 0;
  for (size_t i = 0; i < n; ++i)
    if (observed[i]) {
      truth.samples[out] = truth.samples[i];
      truth.sample_labels[out] = truth.sample_labels[i];
      ++out;
    }
  truth.samples.resize(out);
  truth.sample_labels.resize(out);
  truth.visibility = config.visibility;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (sensor)
    spdlog::debug("truth visibility (sensor): {} drawn, {} pass the left camera's pixel test, {} its exact ray, {} also "
                  "lit by the projector, {} also seen by the right camera (observed); {} rays, {:.2f} s for {} views",
                  n, truth.samples_seen_left, truth.samples_seen_left_exact, truth.samples_lit, out, rays, seconds,
                  views.size());
  else
    spdlog::debug("truth visibility (left): {} drawn, {} pass the left camera's pixel test (observed); {:.2f} s for {} views",
                  n, out, seconds, views.size());
}

double object_extent(const Mesh& mesh, const std::vector<int32_t>& labels) {
  Eigen::AlignedBox3f box;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (labels[t] > 0)
      for (uint32_t v : mesh.triangles[t]) box.extend(mesh.vertices[v]);
  return box.isEmpty() ? 0.0 : static_cast<double>(box.diagonal().norm());
}

}  // namespace

Mesh simulated_scene_mesh(const io::RobiScene& scene, std::vector<int32_t>& labels) {
  require(!scene.objects.empty(), "the scene has no ground-truth object poses",
          (scene.scene_dir / "GT_world2obj.json").string(), "regenerate the scene with binfuse simulate");
  const Mesh model = load_object_model(scene);
  Mesh all;
  labels.clear();
  for (const auto& [name, T] : scene.objects) {
    const int32_t label = io::object_label(name);
    require(label > 0, "object name '" + name + "' is not of the form Object_<k>",
            (scene.scene_dir / "GT_world2obj.json").string(), "name the objects Object_1, Object_2, ...");
    append_mesh(all, labels, model, T, label);
  }
  const auto bin_path = scene.scene_dir / "Sim" / "bin.stl";
  if (std::filesystem::exists(bin_path)) append_mesh(all, labels, io::import_cad(bin_path), Pose::Identity(), 0);
  return all;
}

namespace {

TruthSurface truth_from_simulation(const io::RobiScene& scene, const std::vector<size_t>& views,
                                   const TruthConfig& config) {
  const nlohmann::json sim = io::read_json_file(io::sim_scene_file(scene.scene_dir));
  require(!scene.objects.empty(), "the scene has no ground-truth object poses",
          (scene.scene_dir / "GT_world2obj.json").string(), "regenerate the scene with binfuse simulate");
  std::vector<int32_t> labels;
  Mesh all = simulated_scene_mesh(scene, labels);

  TruthSurface truth;
  truth.source = config.visibility == TruthVisibility::sensor
                     ? "simulation (exact meshes; seen by left camera, right camera and projector)"
                     : "simulation (exact meshes; seen by the left camera)";
  std::vector<Eigen::Vector3f> normals;
  sample_surface(all, labels, config.sample_spacing_mm, config.seed, truth.samples, truth.sample_labels, &normals);
  truth.samples_drawn = truth.samples.size();
  keep_seen_samples(scene, views, sim, all, normals, config, truth);
  truth.object_extent_mm = object_extent(all, labels);
  truth.surface = std::make_unique<ClosestPointSurface>(std::move(all), std::move(labels));
  return truth;
}

TruthSurface truth_from_gt_depth(const io::RobiScene& scene, const std::vector<size_t>& views,
                                 const TruthConfig& config) {
  fusion::GridConfig grid_config;
  grid_config.voxel_size_mm = config.gt_voxel_size_mm;
  fusion::SparseGrid<fusion::TsdfVoxel> grid(grid_config);
  fusion::IntegrationConfig integration;
  integration.truncation_mm = config.gt_truncation_mm;
  const fusion::TsdfPolicy policy(fusion::TsdfConfig{});
  for (size_t v : views) {
    if (!scene.views[v].has_gt_depth) continue;
    fusion::integrate(grid, scene.load_gt_depth(v), scene.rig.left, scene.views[v].T_world_camera, integration, policy);
  }
  Mesh mesh = fusion::extract_mesh(grid, fusion::TsdfSurface{1.0f});
  require(!mesh.triangles.empty(), "TSDF fusion of GT_Depth_Raw gave no surface", scene.gt_depth_dir.string(),
          "check that the evaluated views have GT depth files");
  mesh.vertex_attributes.clear();
  mesh.normals.clear();
  // Label each GT triangle with the object whose posed model is nearest (within the band).
  std::vector<int32_t> labels(mesh.triangles.size(), 0);
  if (std::filesystem::exists(scene.object_model_path()) && !scene.objects.empty()) {
    const Mesh model = io::import_cad(scene.object_model_path());
    Mesh objects;
    std::vector<int32_t> object_labels;
    for (const auto& [name, T] : scene.objects) append_mesh(objects, object_labels, model, T, io::object_label(name));
    const ClosestPointSurface object_surface(std::move(objects), std::move(object_labels));
    tbb::parallel_for(size_t{0}, mesh.triangles.size(), [&](size_t t) {
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3f c = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0f;
      const ClosestPoint cp = object_surface.closest(c, static_cast<float>(config.object_band_mm));
      labels[t] = cp.found ? std::max(cp.label, 1) : 0;
    });
  } else {
    std::fill(labels.begin(), labels.end(), 1);  // no models: the whole GT surface counts
  }
  TruthSurface truth;
  truth.source = "TSDF of GT_Depth_Raw";
  sample_surface(mesh, labels, config.sample_spacing_mm, config.seed, truth.samples, truth.sample_labels);
  truth.samples_drawn = truth.samples.size();  // the GT mesh is made of seen surface only
  truth.samples_seen_left = truth.samples.size();
  truth.sensor_poses_source = "none: GT_Depth_Raw was measured through the sensor";
  truth.object_extent_mm = object_extent(mesh, labels);
  truth.surface = std::make_unique<ClosestPointSurface>(std::move(mesh), std::move(labels));
  return truth;
}

}  // namespace

void sample_surface(const Mesh& mesh, const std::vector<int32_t>& labels, double spacing_mm, uint64_t seed,
                    std::vector<Eigen::Vector3f>& samples, std::vector<int32_t>& sample_labels,
                    std::vector<Eigen::Vector3f>* sample_normals) {
  samples.clear();
  sample_labels.clear();
  if (sample_normals) sample_normals->clear();
  const double per_area = 1.0 / (spacing_mm * spacing_mm);
  // How many samples this spacing draws, from the labelled area, before anything is allocated: a
  // tiny spacing used to end in std::bad_alloc (F6). Each triangle draws at most area / s^2 + 1.
  double area_mm2 = 0.0;
  size_t labelled = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (labels[t] <= 0) continue;
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>();
    area_mm2 += 0.5 * (mesh.vertices[tri[1]].cast<double>() - a).cross(mesh.vertices[tri[2]].cast<double>() - a).norm();
    ++labelled;
  }
  const double most = area_mm2 * per_area + static_cast<double>(labelled);
  if (!(most <= static_cast<double>(kMaxTruthSamples))) {
    const double room = static_cast<double>(kMaxTruthSamples) - static_cast<double>(labelled);
    const double finest = room > 0.0 ? std::sqrt(area_mm2 / room) : std::numeric_limits<double>::infinity();
    // The finest spacing that fits, rounded up to two significant digits (so that it fits too).
    const double step = std::isfinite(finest) && finest > 0.0 ? std::pow(10.0, std::floor(std::log10(finest)) - 1.0) : 1.0;
    const double suggested = std::isfinite(finest) ? std::ceil(1.001 * finest / step) * step : finest;
    const double spacing_default = TruthConfig{}.sample_spacing_mm;
    throw Error(fmt::format("a truth sample every {:g} mm would draw about {:.3g} samples over {:.0f} mm^2 of object "
                            "surface, more than the {} one evaluation may hold",
                            spacing_mm, area_mm2 * per_area, area_mm2, kMaxTruthSamples),
                "sample_spacing_mm",
                suggested <= spacing_default
                    ? fmt::format("use the default {:g} mm (SPEC §9), or no less than {:g} mm", spacing_default, suggested)
                    : fmt::format("use a spacing of at least {:g} mm (the default {:g} mm is too fine for this "
                                  "surface)",
                                  suggested, spacing_default));
  }
  const auto expected = static_cast<size_t>(area_mm2 * per_area + 0.5 * static_cast<double>(labelled));
  samples.reserve(expected);
  sample_labels.reserve(expected);
  if (sample_normals) sample_normals->reserve(expected);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (labels[t] <= 0) continue;
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>(), b = mesh.vertices[tri[1]].cast<double>(),
                          c = mesh.vertices[tri[2]].cast<double>();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    const Eigen::Vector3f normal = area > 0.0 ? Eigen::Vector3f((cross / (2.0 * area)).cast<float>()) : Eigen::Vector3f::Zero();
    uint64_t state = splitmix64(seed ^ splitmix64(t + 1));
    const auto count = static_cast<size_t>(std::floor(area * per_area + uniform01(state)));
    for (size_t k = 0; k < count; ++k) {
      double r1 = uniform01(state), r2 = uniform01(state);
      if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;  // fold the square onto the triangle
      samples.push_back((a + r1 * (b - a) + r2 * (c - a)).cast<float>());
      sample_labels.push_back(labels[t]);
      if (sample_normals) sample_normals->push_back(normal);
    }
  }
}

bool is_simulated_scene(const io::RobiScene& scene) {
  return std::filesystem::exists(io::sim_scene_file(scene.scene_dir));
}

TruthSurface load_truth(const io::RobiScene& scene, const std::vector<size_t>& views, const TruthConfig& config) {
  config.validate();
  for (size_t v : views)
    require(v < scene.views.size(), "view index " + std::to_string(v) + " is out of range", scene.scene_dir.string(),
            "choose views of the scene");
  TruthSurface truth;
  if (is_simulated_scene(scene)) {
    truth = truth_from_simulation(scene, views, config);
  } else {
    const bool any_gt = std::any_of(views.begin(), views.end(), [&](size_t v) { return scene.views[v].has_gt_depth; });
    require(any_gt, "the scene has no ground truth: neither Sim/scene.json nor GT_Depth_Raw depth maps",
            scene.scene_dir.string(),
            "evaluate a simulated scene (binfuse simulate) or a ROBI scene with its GT_Depth_Raw folder");
    truth = truth_from_gt_depth(scene, views, config);
  }
  for (size_t v : views) truth.views.push_back(scene.views[v].name);
  return truth;
}

}  // namespace binfuse::eval
