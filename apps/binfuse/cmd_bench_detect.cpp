// binfuse bench-detect: the paper's Table 2 (SPEC §10.2): detection rates of the PPF detector per
// bin type, part and input on simulated ROBI-like scenes. Inputs per scene <Object>/Scene_<n>:
//   single-view  the top-centre view's raw depth, back-projected
//   tsdf, tsdf-wthr, psdf   <fused>/<Object>/Scene_<n>/<method>.ply (written by bench-recon)
//   gt-mesh      the true part meshes at their GT poses plus the bin (Sim/bin.stl), sampled at
//                tau_d / 4, the samples facing the top-centre camera
// Every input is cropped to the bin interior (walls and floor cut by --floor-margin-mm, as a cell
// that knows its bin's pose does) and its normals are estimated the same way (PCA on the tau_d
// cloud, oriented to the top-centre camera). Writes table2[bin][part][input] in percent, and with
// --poses-dir every run's hypotheses in detect's schema, labelled against the scene's ground truth.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <map>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/detection.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/json_util.h"
#include "binfuse/pose/ppf_detector.h"
#include "binfuse/pose/sampling.h"
#include "command.h"
#include "detect_inputs.h"

namespace binfuse::cli {
namespace {

const std::vector<std::string> kInputs = {"single-view", "tsdf", "tsdf-wthr", "psdf", "gt-mesh"};

struct BenchDetectArgs {
  std::string data, fused, scenes = "test", out_json, cache_dir = "out/bench-detect/models", inputs = "all";
  std::string poses_dir;  // empty: no per-run pose files
  int threads = 0;
  double floor_margin_mm = 1.5;
  bool no_icp = false;
  pose::PpfConfig config;
};

struct SceneId {
  std::string part;
  int number = 0;
  std::string id() const { return part + "/Scene_" + std::to_string(number); }
};

// n of a folder name "Scene_<n>" (digits only), or -1. (std::regex trips GCC 12's
// -Wmaybe-uninitialized in the sanitizer build.)
int scene_number(const std::string& name) {
  const std::string prefix = "Scene_";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0 || name.size() > prefix.size() + 9)
    return -1;
  int n = 0;
  for (size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    n = n * 10 + (name[i] - '0');
  }
  return n;
}

std::vector<SceneId> list_scenes(const BenchDetectArgs& a) {
  std::vector<SceneId> out;
  const std::filesystem::path data(a.data);
  require(std::filesystem::is_directory(data), "the dataset folder does not exist", "--data " + a.data,
          "pass the dataset root (<root>/<Object>/Scene_<n>)");
  auto scan = [&](const std::filesystem::path& root) {
    std::vector<SceneId> found;
    if (!std::filesystem::is_directory(root)) return found;
    for (const auto& obj : std::filesystem::directory_iterator(root)) {
      if (!obj.is_directory()) continue;
      for (const auto& sc : std::filesystem::directory_iterator(obj.path())) {
        const int number = scene_number(sc.path().filename().string());
        if (sc.is_directory() && number >= 0) found.push_back({obj.path().filename().string(), number});
      }
    }
    return found;
  };
  if (a.scenes == "test") {
    // bench-recon fuses the test split only: the scenes with a folder under --fused.
    require(!a.fused.empty(), "--scenes test needs --fused", "--scenes", "pass --fused <dir> or list the scenes");
    out = scan(a.fused);
  } else if (a.scenes == "all") {
    out = scan(data);
  } else {
    std::stringstream ss(a.scenes);
    for (std::string item; std::getline(ss, item, ',');) {
      const auto slash = item.find('/');
      const int number = slash == std::string::npos ? -1 : scene_number(item.substr(slash + 1));
      require(number >= 0, "'" + item + "' is not <Object>/Scene_<n>", "--scenes",
              "use test, all or a comma-separated list like Gear/Scene_2,Zigzag/Scene_3");
      out.push_back({item.substr(0, slash), number});
    }
  }
  std::sort(out.begin(), out.end(), [](const SceneId& x, const SceneId& y) {
    return x.part < y.part || (x.part == y.part && x.number < y.number);
  });
  require(!out.empty(), "no scenes to run", "--scenes " + a.scenes, "check --data / --fused");
  return out;
}

// The true part meshes at their GT poses plus the bin, sampled, keeping the samples that face the camera.
PointCloud gt_mesh_cloud(const io::RobiScene& scene, const Mesh& part, double spacing_mm, const Eigen::Vector3d& camera) {
  PointCloud out;
  auto add = [&](const PointCloud& s, const Pose& T) {
    for (size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d p = T * s.points[i].cast<double>();
      if ((T.linear() * s.normals[i].cast<double>()).dot(camera - p) > 0.0) out.points.push_back(p.cast<float>());
    }
  };
  const PointCloud part_samples = pose::sample_mesh_surface(part, spacing_mm);
  for (const auto& [name, T] : scene.objects) add(part_samples, T);
  const auto bin_file = scene.scene_dir / "Sim" / "bin.stl";
  if (std::filesystem::exists(bin_file)) add(pose::sample_mesh_surface(io::import_cad(bin_file), spacing_mm), Pose::Identity());
  return out;
}

void run_bench_detect(BenchDetectArgs& a) {
  require(!a.out_json.empty(), "no output file", "--out-json", "pass --out-json results.json");
  ThreadLimit threads(a.threads);
  std::vector<std::string> inputs = kInputs;
  if (a.inputs != "all") {
    inputs.clear();
    std::stringstream ss(a.inputs);
    for (std::string item; std::getline(ss, item, ',');) {
      require(std::find(kInputs.begin(), kInputs.end(), item) != kInputs.end(), "unknown input '" + item + "'",
              "--inputs", "use all or a list of single-view,tsdf,tsdf-wthr,psdf,gt-mesh");
      inputs.push_back(item);
    }
  }
  const std::vector<SceneId> scenes = list_scenes(a);
  // tally[threshold][bin][part][input]
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, eval::DetectionTally>>>> tally;
  std::map<std::string, double> seconds, runs;
  nlohmann::json scene_rows = nlohmann::json::array(), notes = nlohmann::json::array();
  std::map<std::string, LoadedModel> models;
  for (const SceneId& s : scenes) {
    const auto dir = std::filesystem::path(a.data) / s.part / ("Scene_" + std::to_string(s.number));
    if (!std::filesystem::exists(dir / "Sim" / "scene.json")) {
      const std::string msg = s.id() + ": skipped, no Sim/ ground truth (visibility) in " + dir.string();
      std::cerr << "note: " << msg << "\n";
      notes.push_back(msg);
      continue;
    }
    const io::RobiScene scene = io::read_robi_scene(dir);
    const std::string bin = eval::bin_of(scene);
    if (!models.count(s.part)) {
      const auto model_file = scene.object_model_path();
      models[s.part] = load_model(model_file, 1.0, a.config.model,
                                  std::filesystem::path(a.cache_dir) / (s.part + ".ppf"));
    }
    const LoadedModel& model = models[s.part];
    const pose::PoseErrorMetric metric(model.vertices);
    const pose::PoseErrorKind kind = eval::error_kind_of(scene);
    const size_t view = eval::top_centre_view_index(scene);
    const auto instances = eval::read_ground_truth_instances(scene, scene.views[view].name);
    std::optional<DetectionTruth> truth;
    if (!a.poses_dir.empty()) truth = read_detection_truth(scene, view);
    eval::DetectionProtocolConfig p05, p01;
    p01.visibility_threshold = 0.1;
    int k_max = 0;
    for (const auto& g : instances) k_max += g.visib_fract >= p01.visibility_threshold;
    pose::PpfConfig config = a.config;
    config.max_hypotheses = std::max(1, k_max);
    config.refine_icp = !a.no_icp;
    config.recompute_normals = true;  // SPEC §10.1: the same normals for every input
    const Eigen::Vector3d camera = scene.views[view].T_world_camera.translation();
    config.viewpoint = camera;
    const nlohmann::json sim = io::read_json_file(dir / "Sim" / "scene.json");
    if (sim.contains("bin_inner_mm")) {
      const auto inner = sim["bin_inner_mm"].get<std::vector<double>>();
      const auto m = static_cast<float>(a.floor_margin_mm);
      config.crop_box = Eigen::AlignedBox3f(
          Eigen::Vector3f(static_cast<float>(-inner[0] / 2) + m, static_cast<float>(-inner[1] / 2) + m, m),
          Eigen::Vector3f(static_cast<float>(inner[0] / 2) - m, static_cast<float>(inner[1] / 2) - m,
                          static_cast<float>(inner[2] + model.ppf.diameter_mm)));
    }
    nlohmann::json row = {{"scene", s.id()}, {"bin", bin}, {"view", scene.views[view].name},
                          {"instances", instances.size()}, {"k_0.5", 0}, {"k_0.1", k_max}};
    for (const std::string& input : inputs) {
      PointCloud cloud;
      if (input == "single-view") {
        cloud = cloud_from_view(scene, view);
      } else if (input == "gt-mesh") {
        cloud = gt_mesh_cloud(scene, io::import_cad(scene.object_model_path()), 0.25 * model.ppf.quantisation.distance_step_mm,
                              camera);
      } else {
        const auto ply = std::filesystem::path(a.fused) / s.part / ("Scene_" + std::to_string(s.number)) / (input + ".ply");
        if (a.fused.empty() || !std::filesystem::exists(ply)) {
          const std::string msg = s.id() + ": input " + input + " skipped, no " + ply.string();
          std::cerr << "note: " << msg << "\n";
          notes.push_back(msg);
          continue;
        }
        cloud = cloud_from_ply(ply);
      }
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<eval::ScoredPose> hyps;
      pose::PpfDetection det;
      std::string failure;
      try {
        det = pose::detect(model.ppf, cloud, config, s.id() + " " + input);
        for (const auto& h : det.hypotheses) hyps.push_back({h.T_scene_model, h.score});
      } catch (const Error& e) {
        failure = e.what();
        const std::string msg = s.id() + ": input " + input + ": " + failure + " (counted as no detection)";
        std::cerr << "note: " << msg << "\n";
        notes.push_back(msg);
      }
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (truth) {
        // detect's schema (hypotheses_json, add_truth_labels), one file per scene and input.
        nlohmann::json doc = {{"model", scene.object_model_path().string()}, {"scene", dir.string()}, {"input", input},
                              {"diameter_mm", model.ppf.diameter_mm}, {"detect_seconds", dt},
                              {"T_world_camera", io::pose_to_json(scene.views[view].T_world_camera)},
                              {"hypotheses", hypotheses_json(det.hypotheses, scene.views[view].T_world_camera)}};
        if (!failure.empty()) doc["error"] = failure;
        add_truth_labels(doc, *truth, metric, model.ppf.diameter_mm);
        io::write_json_file(std::filesystem::path(a.poses_dir) /
                                fmt::format("{}_Scene_{}_{}.json", s.part, s.number, input),
                            doc, 2);
      }
      seconds[input] += dt;
      runs[input] += 1;
      const eval::SceneMatch m05 = eval::match_detections(hyps, instances, metric, kind, model.ppf.diameter_mm, p05);
      const eval::SceneMatch m01 = eval::match_detections(hyps, instances, metric, kind, model.ppf.diameter_mm, p01);
      row["k_0.5"] = m05.counted;
      row[input] = {{"matched_0.5", m05.matched}, {"matched_0.1", m01.matched}, {"seconds", dt}, {"points", cloud.size()},
                    {"best_error_mm_0.1", m01.best_error_mm}};
      for (const auto& [thr, m] : {std::pair{"0.5", m05}, std::pair{"0.1", m01}})
        for (const std::string& b : {bin, std::string("total")})
          for (const std::string& part : {s.part, std::string("total")}) tally[thr][b][part][input].add(m);
      std::cout << fmt::format("{} {} {}: {}/{} (visib >= 0.5), {}/{} (>= 0.1), {:.1f} s\n", s.id(), bin, input, m05.matched,
                               m05.counted, m01.matched, m01.counted, dt);
    }
    scene_rows.push_back(row);
  }
  auto table = [&](const std::string& thr, bool counts) {
    nlohmann::json t = nlohmann::json::object();
    for (const auto& [b, parts] : tally[thr])
      for (const auto& [part, ins] : parts)
        for (const auto& [input, tl] : ins) {
          if (counts) {
            t[b][part][input] = {{"matched", tl.matched}, {"instances", tl.instances}};
          } else {
            const double r = tl.rate_percent();
            t[b][part][input] = std::isnan(r) ? nlohmann::json(nullptr) : nlohmann::json(r);
          }
        }
    return t;
  };
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [input, s] : seconds) timing[input] = s / std::max(1.0, runs[input]);
  const nlohmann::json out = {
      {"table2", table("0.5", false)},
      {"table2_visib_0.1", table("0.1", false)},
      {"counts", table("0.5", true)},
      {"counts_visib_0.1", table("0.1", true)},
      {"paper_total_percent", {{"single-view", 14.9}, {"tsdf", 58.1}, {"tsdf-wthr", 54.9}, {"psdf", 64.2}, {"gt-mesh", 85.9}}},
      {"mean_detect_seconds", timing},
      {"scenes", scene_rows},
      {"notes", notes},
      {"settings", {{"sampling_ratio", a.config.model.sampling_ratio}, {"angle_bins", a.config.model.angle_bins},
                    {"reference_point_step", a.config.reference_point_step}, {"peak_ratio", a.config.peak_ratio},
                    {"feature_spread_fraction", a.config.feature_spread_fraction},
                    {"alpha_spread_fraction", a.config.alpha_spread_fraction},
                    {"skip_coplanar_pairs", a.config.model.skip_coplanar_pairs}, {"icp", !a.no_icp},
                    {"floor_margin_mm", a.floor_margin_mm}, {"normals", "PCA k = 10 on the tau_d cloud, towards the top-centre camera"},
                    {"protocol", "top-k by score, greedy one-to-one, error < 0.1 d (ADD, ADD-S for symmetric parts), "
                                 "instances with visib_fract >= 0.5 in the top-centre view (0.1 in table2_visib_0.1)"}}}};
  io::write_json_file(a.out_json, out, 2);
  std::cout << "-> " << a.out_json << "\n";
}

const RegisterCommand reg("bench-detect", [](CLI::App& app) {
  auto a = std::make_shared<BenchDetectArgs>();
  CLI::App* sub = app.add_subcommand("bench-detect", "Table 2: PPF detection rates per bin, part and input (SPEC §10.2)");
  sub->add_option("--data", a->data, "dataset root (<root>/<Object>/Scene_<n> with Sim/)")->required();
  sub->add_option("--fused", a->fused, "bench-recon's fused meshes: <fused>/<Object>/Scene_<n>/<method>.ply");
  sub->add_option("--scenes", a->scenes, "test (the scenes under --fused), all, or Gear/Scene_2,...")->capture_default_str();
  sub->add_option("--inputs", a->inputs, "all or a list of single-view,tsdf,tsdf-wthr,psdf,gt-mesh")->capture_default_str();
  sub->add_option("--out-json", a->out_json, "output JSON (table2[bin][part][input])")->required();
  sub->add_option("--cache-dir", a->cache_dir, "trained models, <part>.ppf")->capture_default_str();
  sub->add_option("--poses-dir", a->poses_dir,
                  "write every run's top-k hypotheses as <dir>/<Object>_Scene_<n>_<input>.json (detect's schema, "
                  "with correct / error_mm / gt_instance and truth_poses; default: none)");
  sub->add_option("--floor-margin-mm", a->floor_margin_mm, "crop: cut this much off the bin floor and walls")
      ->capture_default_str();
  sub->add_option("--reference-step", a->config.reference_point_step, "every N-th scene point is a reference point")
      ->capture_default_str();
  sub->add_flag("--no-icp", a->no_icp, "skip the ICP refinement");
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run_bench_detect(*a); });
});

}  // namespace
}  // namespace binfuse::cli
