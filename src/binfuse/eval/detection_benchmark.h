// The paper's Table 2 protocol (SPEC §10.2): detection rates of the PPF detector per bin type, part
// and input on simulated ROBI-like scenes (the library behind `binfuse bench-detect`). Inputs per
// scene <Object>/Scene_<n>:
//   single-view  the top-centre view's raw depth, back-projected
//   tsdf, tsdf-wthr, psdf   <fused>/<Object>/Scene_<n>/<method>.ply (written by bench-recon)
//   gt-mesh      the true part meshes at their GT poses plus the bin (Sim/bin.stl), sampled at
//                tau_d / 4, the samples facing the top-centre camera
// Every input is cropped to the bin interior (walls and floor cut by floor_margin_mm, as a cell that
// knows its bin's pose does) and its normals are estimated the same way (PCA on the tau_d cloud,
// oriented to the top-centre camera).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/eval/detection.h"
#include "binfuse/eval/detection_inputs.h"
#include "binfuse/pose/ppf_detector.h"

namespace binfuse::eval {

// The inputs of Table 2, in its column order.
const std::vector<std::string>& detection_inputs();

// The detector's side of the protocol: the settings a trained model and a scene's detection use.
// bench-detect's DetectionBenchmarkConfig is these plus its inputs; bench-nbv measures the
// detection rate of its fused meshes with the same (eval/nbv_benchmark.h).
struct DetectorSettings {
  std::filesystem::path model_cache_dir;  // trained models <part>.ppf (empty: no cache)
  double floor_margin_mm = 1.5;           // crop: cut this much off the bin floor and walls
  bool icp = true;
  pose::PpfConfig ppf;
  // Throws binfuse::Error naming the field after `prefix` (floor_margin_mm, or a PPF setting:
  // ppf.<field>, e.g. ppf.reference_point_step).
  void validate(const std::string& prefix = "") const;
};

struct DetectionBenchmarkConfig : DetectorSettings {
  std::vector<std::string> inputs = detection_inputs();
  std::filesystem::path fused;            // bench-recon's meshes (empty: the fused inputs are skipped)
  std::filesystem::path poses_dir;        // every run's hypotheses, detect's schema (empty: none)
  // Throws binfuse::Error naming the field (inputs for an unknown input, or as
  // DetectorSettings::validate).
  void validate() const;
};

struct SceneRef {
  std::string part;
  int number = 0;
  std::string id() const { return part + "/Scene_" + std::to_string(number); }
};

// The scenes: "test" (the scenes with a folder under `fused`), "all" (every <Object>/Scene_<n>
// under `data`), both sorted by part, then number, or a list "Gear/Scene_2,Zigzag/Scene_3" in its
// order. Throws binfuse::Error naming `data` / the spec when there is nothing to run, and naming
// "scenes" for a listed scene that has no folder under `data` or is listed twice.
std::vector<SceneRef> detection_scenes(const std::filesystem::path& data, const std::filesystem::path& fused,
                                       const std::string& spec);

struct DetectionRun {
  std::string input;
  SceneMatch visib_05, visib_01;  // matched among the instances with visib_fract >= 0.5 / 0.1
  double seconds = 0.0;           // detection (with ICP), not loading
  size_t points = 0;              // of the input cloud before the crop
  // The detector's error (e.g. no scene point inside the crop box). Such a run counts as no
  // detection in the rates (the input gave the detector nothing to find a part in), and
  // make_table2 marks it: failed_runs[bin][part][input] and the scene row's "failure".
  std::string failure;
};

struct SceneDetection {
  SceneRef scene;
  std::string bin, view;
  size_t instances = 0;
  int k_05 = 0, k_01 = 0;
  std::vector<DetectionRun> runs;
  std::vector<std::string> notes;  // skipped inputs, failures
};

// The part's PPF model: trained from scene.object_model_path() with settings.ppf.model, or read
// from settings.model_cache_dir/<part>.ppf when that was trained from the same file with the same
// settings (load_model); kept in `models` under `part`, so each part is loaded once. prefix: the
// caller's name of `settings` in errors, as DetectorSettings::validate takes it ("" or "detector.").
const LoadedModel& part_model(const io::RobiScene& scene, const std::string& part, const DetectorSettings& settings,
                              std::map<std::string, LoadedModel>& models, const std::string& prefix = "");

// One scene's side of the protocol, set up once for any number of input clouds: the top-centre
// view and its instances (k = those with visib_fract >= 0.5, and >= 0.1), the error (ADD, or
// ADD-S when Sim/scene.json's part.symmetry is not "none"), and the detector's settings: the top
// k_0.1 hypotheses, normals recomputed towards the top-centre camera, the crop to the bin interior
// less floor_margin_mm (Sim/scene.json's bin_inner_mm), ICP unless settings.icp is off.
// Holds a reference to `model`, which must outlive it.
class SceneDetector {
 public:
  // Throws binfuse::Error as top_centre_view_index and read_ground_truth_instances do (naming the
  // file that lacks the view or an object), and as settings.validate.
  SceneDetector(const io::RobiScene& scene, const LoadedModel& model, const DetectorSettings& settings);
  // The PPF detector on `cloud` (world frame, mm) and its top-k hypotheses matched greedily one to
  // one to the instances (error < 0.1 d): visib_05 and visib_01. A detector error (e.g. no point in
  // the crop box) is not thrown: it is run.failure, and the run has no hypotheses (no detection).
  // `where` names the run in that error; `detection` (optional) receives the detector's output.
  DetectionRun detect(const PointCloud& cloud, const std::string& input, const std::string& where,
                      pose::PpfDetection* detection = nullptr) const;
  size_t view() const { return view_; }
  const std::string& view_name() const { return view_name_; }
  const std::vector<GroundTruthInstance>& instances() const { return instances_; }
  int k_05() const { return k_05_; }
  int k_01() const { return k_01_; }
  const pose::PpfConfig& ppf() const { return ppf_; }  // as the detector runs
  const LoadedModel& model() const { return model_; }
  const pose::PoseErrorMetric& metric() const { return metric_; }  // over the model's vertices

 private:
  const LoadedModel& model_;
  pose::PoseErrorMetric metric_;
  pose::PoseErrorKind kind_;
  size_t view_ = 0;
  std::string view_name_;
  std::vector<GroundTruthInstance> instances_;
  int k_05_ = 0, k_01_ = 0;
  pose::PpfConfig ppf_;
};

// Runs every input of one scene. `models` caches the trained model per part across calls.
SceneDetection detect_scene(const std::filesystem::path& data, const SceneRef& scene,
                            const DetectionBenchmarkConfig& config, std::map<std::string, LoadedModel>& models);

// How many detection runs took place and how many failed (DetectionRun::failure).
struct DetectionRunCount {
  size_t runs = 0, failed = 0;
  std::string first_failure;  // "<scene id> <input>: <failure>" of the first failed run; empty when none
};
DetectionRunCount count_runs(const std::vector<SceneDetection>& scenes);

// Throws binfuse::Error when Table 2 would say nothing: no run took place (every scene or input was
// skipped; where: "scenes", the problem names `scenes_spec`), or every run failed, so that the
// table would be 0 % throughout (where: "table2", the problem names the first failure).
void check_table2_runs(const DetectionRunCount& count, const std::string& scenes_spec);

// Every scene's detections and the count of their runs.
struct DetectionBenchmark {
  std::vector<SceneDetection> scenes;
  DetectionRunCount count;
};

// The whole Table 2 protocol: the scenes of `scenes_spec` (detection_scenes over data and
// config.fused), detect_scene on each with one model cache, `on_scene` called after each (for
// progress output), the runs counted and check_table2_runs applied. Throws binfuse::Error as
// config.validate, detection_scenes, detect_scene and check_table2_runs do.
DetectionBenchmark run_detection_benchmark(const std::filesystem::path& data, const std::string& scenes_spec,
                                           const DetectionBenchmarkConfig& config,
                                           const std::function<void(const SceneDetection&)>& on_scene = {});

// Table 2 and everything bench-detect writes: table2[bin][part][input] (percent, visib >= 0.5),
// table2_visib_0.1, counts, failed_runs[bin][part][input] (runs whose detector failed, counted as
// no detection in the rates; only cells with failures), the paper's totals, mean detection seconds
// per input, per-scene rows, notes and the settings.
nlohmann::json make_table2(const std::vector<SceneDetection>& scenes, const DetectionBenchmarkConfig& config,
                           const std::vector<std::string>& notes);

}  // namespace binfuse::eval
