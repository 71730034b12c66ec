// One run of `binfuse detect` (SPEC §10.1, §10.2): the part model (trained or from its cache) found
// in a scene (a PLY cloud or mesh, or a ROBI view back-projected into the world), the top-K
// hypotheses and, when the scene has ground truth, each hypothesis labelled correct or not; the
// result is typed, and to_json() gives detect's output file.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "binfuse/core/pose.h"
#include "binfuse/eval/detection_inputs.h"
#include "binfuse/pose/ppf_detector.h"

namespace binfuse::eval {

struct DetectionRequest {
  std::string model;                     // CAD file or trained .ppf (load_model)
  std::string scene;                     // PLY cloud / mesh or ROBI scene folder (load_detection_scene)
  std::string view;                      // ROBI: view name or index; empty: the top-centre view
  bool gt_depth = false;                 // ROBI: GT_Depth_Raw instead of the raw depth
  std::filesystem::path truth;           // ROBI folder with GT_world2obj.json (empty: the scene's own, if any)
  std::filesystem::path model_cache;     // reused .ppf file (empty: none)
  double model_scale = 1.0;              // model coordinates x this = mm
  // PLY scene: the point estimated normals face (a ROBI view's is its camera centre, and giving one
  // with a ROBI scene folder is an error). None: origin.
  std::optional<Eigen::Vector3d> viewpoint;
  pose::PpfConfig ppf;                   // max_hypotheses = K, refine_icp, crop_box, model sampling ...
};

struct DetectionReport {
  std::string model, scene, input;       // as requested; input: what the cloud is ("view_3 raw depth", a file name)
  double diameter_mm = 0.0;
  size_t model_samples = 0, model_pairs = 0;
  bool model_from_cache = false;
  double train_seconds = 0.0, detect_seconds = 0.0;
  Pose T_world_camera = Pose::Identity();  // identity for a PLY scene
  std::vector<pose::PoseHypothesis> hypotheses;  // by score, highest first
  pose::PpfStats stats;
  std::optional<DetectionTruth> truth;
  std::vector<HypothesisLabel> labels;     // one per hypothesis when there is truth, else empty

  // Hypotheses labelled correct.
  size_t correct_count() const;
  // detect's JSON: model, scene, input, model and timing fields, T_world_camera, frames, stats,
  // hypotheses (hypotheses_json) and, with truth, the labels and truth fields (write_truth_labels).
  nlohmann::json to_json() const;
};

// Checks the request's detector settings (ppf with the viewpoint, as "PPF config"; a viewpoint with
// a ROBI scene folder is refused), loads the scene, its truth and the model, warns on a unit
// mismatch and detects. Throws binfuse::Error as load_detection_scene, detection_truth, load_model
// and pose::detect do.
DetectionReport run_detection(const DetectionRequest& request);

}  // namespace binfuse::eval
