#include "binfuse/eval/detection_benchmark.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/sim_scene_file.h"
#include "binfuse/pose/sampling.h"

namespace binfuse::eval {

namespace {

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

std::vector<SceneRef> scan(const std::filesystem::path& root) {
  std::vector<SceneRef> found;
  if (!std::filesystem::is_directory(root)) return found;
  for (const auto& obj : std::filesystem::directory_iterator(root)) {
    if (!obj.is_directory()) continue;
    for (const auto& sc : std::filesystem::directory_iterator(obj.path())) {
      const int number = scene_number(sc.path().filename().string());
      if (sc.is_directory() && number >= 0) found.push_back({obj.path().filename().string(), number});
    }
  }
  return found;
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

void sort_scenes(std::vector<SceneRef>& scenes) {
  std::sort(scenes.begin(), scenes.end(), [](const SceneRef& x, const SceneRef& y) {
    return x.part < y.part || (x.part == y.part && x.number < y.number);
  });
}

}  // namespace

const std::vector<std::string>& detection_inputs() {
  static const std::vector<std::string> inputs = {"single-view", "tsdf", "tsdf-wthr", "psdf", "gt-mesh"};
  return inputs;
}

void DetectorSettings::validate(const std::string& prefix) const {
  require(std::isfinite(floor_margin_mm) && floor_margin_mm >= 0.0, "the floor margin must be >= 0 mm",
          prefix + "floor_margin_mm", "use 1.5");
  // The detector's own settings, before any scene or model is loaded (F4: --reference-step 0 used
  // to fail every run, each counted as no detection, and give a Table 2 of 0 %).
  ppf.validate(prefix + "ppf");
}

void DetectionBenchmarkConfig::validate() const {
  require(!inputs.empty(), "no detection input given", "inputs",
          "use some of single-view, tsdf, tsdf-wthr, psdf, gt-mesh");
  for (const auto& in : inputs)
    require(std::find(detection_inputs().begin(), detection_inputs().end(), in) != detection_inputs().end(),
            "unknown detection input '" + in + "'", "inputs",
            "use some of single-view, tsdf, tsdf-wthr, psdf, gt-mesh");
  DetectorSettings::validate();
}

std::vector<SceneRef> detection_scenes(const std::filesystem::path& data, const std::filesystem::path& fused,
                                       const std::string& spec) {
  std::vector<SceneRef> out;
  require(std::filesystem::is_directory(data), "the dataset folder does not exist", data.string(),
          "pass the dataset root (<root>/<Object>/Scene_<n>)");
  if (spec == "test") {
    // bench-recon fuses the test split only: the scenes with a folder under `fused`.
    require(!fused.empty(), "the test scenes are those under the fused meshes' folder, and none was given", "fused",
            "pass bench-recon's <work>/fused or list the scenes");
    out = scan(fused);
    sort_scenes(out);
  } else if (spec == "all") {
    out = scan(data);
    sort_scenes(out);
  } else {  // a list runs in its order (a long run can interleave the parts)
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
      const auto slash = item.find('/');
      const int number = slash == std::string::npos ? -1 : scene_number(item.substr(slash + 1));
      require(number >= 0, "'" + item + "' is not <Object>/Scene_<n>", "scenes",
              "use test, all or a comma-separated list like Gear/Scene_2,Zigzag/Scene_3");
      const SceneRef ref{item.substr(0, slash), number};
      // Twice in the list would run it twice and count it twice in the pooled rates.
      require(std::none_of(out.begin(), out.end(), [&](const SceneRef& r) { return r.id() == ref.id(); }),
              "the scene '" + ref.id() + "' is listed twice", "scenes", "list each scene once");
      out.push_back(ref);
      // A listed scene that is not there is a mistake, not a scene to skip (F4).
      const auto dir = data / out.back().part / ("Scene_" + std::to_string(number));
      require(std::filesystem::is_directory(dir), "the listed scene '" + item + "' does not exist (no folder " +
                                                      dir.string() + ")",
              "scenes", "list scenes that are under the dataset root, or use all");
    }
  }
  require(!out.empty(), "no scenes to run", "scenes " + spec, "check the dataset and fused folders");
  return out;
}

const LoadedModel& part_model(const io::RobiScene& scene, const std::string& part, const DetectorSettings& settings,
                              std::map<std::string, LoadedModel>& models, const std::string& prefix) {
  if (!models.count(part))
    models[part] = load_model(scene.object_model_path(), 1.0, settings.ppf.model,
                              settings.model_cache_dir.empty() ? std::filesystem::path{}
                                                               : settings.model_cache_dir / (part + ".ppf"),
                              prefix + "ppf.model");
  return models.at(part);
}

SceneDetector::SceneDetector(const io::RobiScene& scene, const LoadedModel& model, const DetectorSettings& settings)
    : model_(model), metric_(model.vertices), kind_(error_kind_of(scene)) {
  settings.validate();
  view_ = top_centre_view_index(scene);
  view_name_ = scene.views[view_].name;
  instances_ = read_ground_truth_instances(scene, view_name_);
  DetectionProtocolConfig p05, p01;
  p01.visibility_threshold = 0.1;
  for (const auto& g : instances_) {
    k_05_ += g.visib_fract >= p05.visibility_threshold ? 1 : 0;
    k_01_ += g.visib_fract >= p01.visibility_threshold ? 1 : 0;
  }
  ppf_ = settings.ppf;
  ppf_.max_hypotheses = std::max(1, k_01_);
  ppf_.refine_icp = settings.icp;
  ppf_.recompute_normals = true;  // SPEC §10.1: the same normals for every input
  ppf_.viewpoint = scene.views[view_].T_world_camera.translation();
  // The bin's size for the crop; bench-detect runs on simulated scenes only (an Error names a missing file).
  const auto sim_file = io::sim_scene_file(scene.scene_dir);
  require(std::filesystem::exists(sim_file), "the scene has no Sim/scene.json (bench-detect needs simulated scenes)",
          sim_file.string(), io::kResimulateFix);
  if (const auto inner = io::read_sim_bin_inner_mm(scene.scene_dir)) {
    const Eigen::Vector3f half = (*inner / 2).cast<float>();
    const auto m = static_cast<float>(settings.floor_margin_mm);
    ppf_.crop_box = Eigen::AlignedBox3f(Eigen::Vector3f(-half.x() + m, -half.y() + m, m),
                                        Eigen::Vector3f(half.x() - m, half.y() - m,
                                                        static_cast<float>(inner->z() + model.ppf.diameter_mm)));
  }
}

DetectionRun SceneDetector::detect(const PointCloud& cloud, const std::string& input, const std::string& where,
                                   pose::PpfDetection* detection) const {
  DetectionRun run;
  run.input = input;
  run.points = cloud.size();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ScoredPose> hyps;
  pose::PpfDetection det;
  try {
    det = pose::detect(model_.ppf, cloud, ppf_, where);
    for (const auto& h : det.hypotheses) hyps.push_back({h.T_scene_model, h.score});
  } catch (const Error& e) {
    run.failure = e.what();
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  DetectionProtocolConfig p05, p01;
  p01.visibility_threshold = 0.1;
  run.visib_05 = match_detections(hyps, instances_, metric_, kind_, model_.ppf.diameter_mm, p05);
  run.visib_01 = match_detections(hyps, instances_, metric_, kind_, model_.ppf.diameter_mm, p01);
  if (detection) *detection = std::move(det);
  return run;
}

SceneDetection detect_scene(const std::filesystem::path& data, const SceneRef& s, const DetectionBenchmarkConfig& a,
                            std::map<std::string, LoadedModel>& models) {
  a.validate();
  SceneDetection out;
  out.scene = s;
  const auto dir = data / s.part / ("Scene_" + std::to_string(s.number));
  if (!std::filesystem::exists(io::sim_scene_file(dir))) {
    out.notes.push_back(s.id() + ": skipped, no Sim/ ground truth (visibility) in " + dir.string());
    return out;
  }
  const io::RobiScene scene = io::read_robi_scene(dir);
  out.bin = bin_of(scene);
  const LoadedModel& model = part_model(scene, s.part, a, models);
  const SceneDetector detector(scene, model, a);
  const size_t view = detector.view();
  out.view = detector.view_name();
  out.instances = detector.instances().size();
  out.k_01 = detector.k_01();
  std::optional<DetectionTruth> truth;
  if (!a.poses_dir.empty()) truth = read_detection_truth(scene, view);
  const Eigen::Vector3d camera = scene.views[view].T_world_camera.translation();
  for (const std::string& input : a.inputs) {
    PointCloud cloud;
    if (input == "single-view") {
      cloud = cloud_from_view(scene, view);
    } else if (input == "gt-mesh") {
      cloud = gt_mesh_cloud(scene, io::import_cad(scene.object_model_path()),
                            0.25 * model.ppf.quantisation.distance_step_mm, camera);
    } else {
      const auto ply = a.fused / s.part / ("Scene_" + std::to_string(s.number)) / (input + ".ply");
      if (a.fused.empty() || !std::filesystem::exists(ply)) {
        out.notes.push_back(s.id() + ": input " + input + " skipped, no " + ply.string());
        continue;
      }
      cloud = cloud_from_ply(ply);
    }
    pose::PpfDetection det;
    DetectionRun run = detector.detect(cloud, input, s.id() + " " + input, truth ? &det : nullptr);
    if (!run.failure.empty())
      out.notes.push_back(s.id() + ": input " + input + ": " + run.failure + " (counted as no detection)");
    if (truth) {
      // detect's schema (hypotheses_json, add_truth_labels), one file per scene and input.
      nlohmann::json doc = {{"model", scene.object_model_path().string()}, {"scene", dir.string()}, {"input", input},
                            {"diameter_mm", model.ppf.diameter_mm}, {"detect_seconds", run.seconds},
                            {"T_world_camera", io::pose_to_json(scene.views[view].T_world_camera)},
                            {"hypotheses", hypotheses_json(det.hypotheses, scene.views[view].T_world_camera)}};
      if (!run.failure.empty()) doc["error"] = run.failure;
      add_truth_labels(doc, *truth, detector.metric(), model.ppf.diameter_mm);
      io::write_json_file(a.poses_dir / fmt::format("{}_Scene_{}_{}.json", s.part, s.number, input), doc, 2);
    }
    out.k_05 = run.visib_05.counted;
    out.runs.push_back(std::move(run));
  }
  return out;
}

DetectionRunCount count_runs(const std::vector<SceneDetection>& scenes) {
  DetectionRunCount count;
  for (const SceneDetection& s : scenes)
    for (const DetectionRun& r : s.runs) {
      ++count.runs;
      if (!r.failure.empty() && count.failed++ == 0) count.first_failure = s.scene.id() + " " + r.input + ": " + r.failure;
    }
  return count;
}

void check_table2_runs(const DetectionRunCount& count, const std::string& scenes_spec) {
  require(count.runs > 0, "no detection ran in '" + scenes_spec + "': every scene or input was skipped (see the notes)",
          "scenes",
          "give scenes simulated by binfuse simulate (with Sim/ ground truth) and, for tsdf / tsdf-wthr / psdf, "
          "the fused meshes of bench-recon");
  require(count.failed < count.runs,
          fmt::format("every detection run failed ({} of {}), so Table 2 would be 0 % throughout; the first: {}",
                      count.failed, count.runs, count.first_failure),
          "table2", "fix the cause named above (the notes list every run)");
}

DetectionBenchmark run_detection_benchmark(const std::filesystem::path& data, const std::string& scenes_spec,
                                           const DetectionBenchmarkConfig& config,
                                           const std::function<void(const SceneDetection&)>& on_scene) {
  config.validate();
  DetectionBenchmark out;
  std::map<std::string, LoadedModel> models;
  for (const SceneRef& s : detection_scenes(data, config.fused, scenes_spec)) {
    out.scenes.push_back(detect_scene(data, s, config, models));
    if (on_scene) on_scene(out.scenes.back());
  }
  out.count = count_runs(out.scenes);
  check_table2_runs(out.count, scenes_spec);
  return out;
}

nlohmann::json make_table2(const std::vector<SceneDetection>& scenes, const DetectionBenchmarkConfig& a,
                           const std::vector<std::string>& extra_notes) {
  // tally[threshold][bin][part][input]
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, DetectionTally>>>> tally;
  std::map<std::string, double> seconds, runs;
  nlohmann::json scene_rows = nlohmann::json::array(), notes = nlohmann::json::array();
  nlohmann::json failed_runs = nlohmann::json::object();  // [bin][part][input]: runs the detector failed
  for (const auto& n : extra_notes) notes.push_back(n);
  for (const SceneDetection& s : scenes) {
    for (const auto& n : s.notes) notes.push_back(n);
    if (s.bin.empty()) continue;  // skipped scene
    nlohmann::json row = {{"scene", s.scene.id()}, {"bin", s.bin},   {"view", s.view},
                          {"instances", s.instances}, {"k_0.5", s.k_05}, {"k_0.1", s.k_01}};
    for (const DetectionRun& r : s.runs) {
      seconds[r.input] += r.seconds;
      runs[r.input] += 1;
      row[r.input] = {{"matched_0.5", r.visib_05.matched}, {"matched_0.1", r.visib_01.matched}, {"seconds", r.seconds},
                      {"points", r.points}, {"best_error_mm_0.1", r.visib_01.best_error_mm}};
      if (!r.failure.empty()) {
        row[r.input]["failure"] = r.failure;
        for (const std::string& b : {s.bin, std::string("total")})
          for (const std::string& part : {s.scene.part, std::string("total")}) {
            nlohmann::json& cell = failed_runs[b][part][r.input];
            cell = cell.is_null() ? 1 : cell.get<int>() + 1;
          }
      }
      for (const auto& [thr, m] : {std::pair{"0.5", &r.visib_05}, std::pair{"0.1", &r.visib_01}})
        for (const std::string& b : {s.bin, std::string("total")})
          for (const std::string& part : {s.scene.part, std::string("total")}) tally[thr][b][part][r.input].add(*m);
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
  return {
      {"table2", table("0.5", false)},
      {"table2_visib_0.1", table("0.1", false)},
      {"counts", table("0.5", true)},
      {"counts_visib_0.1", table("0.1", true)},
      {"paper_total_percent", {{"single-view", 14.9}, {"tsdf", 58.1}, {"tsdf-wthr", 54.9}, {"psdf", 64.2}, {"gt-mesh", 85.9}}},
      {"failed_runs", failed_runs},
      {"mean_detect_seconds", timing},
      {"scenes", scene_rows},
      {"notes", notes},
      {"settings", {{"sampling_ratio", a.ppf.model.sampling_ratio}, {"angle_bins", a.ppf.model.angle_bins},
                    {"reference_point_step", a.ppf.reference_point_step}, {"peak_ratio", a.ppf.peak_ratio},
                    {"feature_spread_fraction", a.ppf.feature_spread_fraction},
                    {"alpha_spread_fraction", a.ppf.alpha_spread_fraction},
                    {"skip_coplanar_pairs", a.ppf.model.skip_coplanar_pairs}, {"icp", a.icp},
                    {"floor_margin_mm", a.floor_margin_mm}, {"normals", "PCA k = 10 on the tau_d cloud, towards the top-centre camera"},
                    {"protocol", "top-k by score, greedy one-to-one, error < 0.1 d (ADD, ADD-S for symmetric parts), "
                                 "instances with visib_fract >= 0.5 in the top-centre view (0.1 in table2_visib_0.1)"}}}};
}

}  // namespace binfuse::eval
