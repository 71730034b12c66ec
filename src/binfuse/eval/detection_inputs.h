// Inputs and outputs of `binfuse detect` and `binfuse bench-detect` (SPEC §10): the PPF model from
// a CAD file (trained, or loaded from a cached .ppf file keyed by the CAD file's bytes and the
// training settings), scene clouds from PLY files or ROBI views, and the hypotheses JSON both
// commands write, labelled against a scene's ground truth (SPEC §10.2) when there is one.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "binfuse/core/mesh.h"
#include "binfuse/core/point_cloud.h"
#include "binfuse/eval/detection.h"
#include "binfuse/io/robi.h"
#include "binfuse/pose/ppf_detector.h"
#include "binfuse/pose/ppf_model.h"

namespace binfuse::eval {

struct LoadedModel {
  pose::PpfModel ppf;
  std::vector<Eigen::Vector3f> vertices;  // the model's vertices (ADD / ADD-S points), mm
  bool from_cache = false;
  double train_seconds = 0.0;
};

// model_file: a .ppf file (loaded as is), a PLY (mesh when it has faces, else a cloud) or any CAD
// format assimp reads; coordinates multiplied by scale_to_mm. cache: when non-empty, a .ppf file
// reused when its fingerprint (file bytes, scale, training settings) matches, else (re)written.
// config_where: the caller's name of `config` in errors (pose::train_ppf_model).
LoadedModel load_model(const std::filesystem::path& model_file, double scale_to_mm,
                       const pose::PpfModelConfig& config, const std::filesystem::path& cache = {},
                       const std::string& config_where = "PPF config.model");

// The vertices (and normals when present) of a PLY cloud or mesh (SPEC §10: meshes are turned
// into clouds by taking their vertices): cloud_from_mesh of the file's mesh.
PointCloud cloud_from_ply(const std::filesystem::path& path);
// A mesh as a detection input: its vertices, and their normals when it has one per vertex.
PointCloud cloud_from_mesh(const Mesh& mesh);

// A ROBI view's raw depth (or GT depth) back-projected into the world frame (mm), no normals.
PointCloud cloud_from_view(const io::RobiScene& scene, size_t view, bool gt_depth = false);

// Logs a warning when the model looks like metres against a millimetre scene (diameter < 1 mm
// while the scene spans more than 100 model diameters). Returns true when it warned.
bool warn_on_unit_mismatch(double model_diameter_mm, const PointCloud& scene, const std::string& model_name);

// The ground truth a detection is labelled against: every GT_world2obj.json instance of a ROBI
// scene folder, with its visib_fract in `view` when Sim/visibility.json has it.
struct DetectionTruth {
  std::filesystem::path source;                   // the scene folder
  std::string view;                               // the view the visibility is from
  std::vector<GroundTruthInstance> instances;
  bool visibility_known = false;                  // false: visib_fract is 1 for all
  pose::PoseErrorKind kind = pose::PoseErrorKind::add;  // ADD-S for symmetric parts (Sim/scene.json)
};

// view: the index of the view whose visibility counts (none: the top-centre view). Throws
// binfuse::Error naming the folder when it has no GT_world2obj.json.
DetectionTruth read_detection_truth(const io::RobiScene& scene, std::optional<size_t> view = std::nullopt);

// The "stats" object of detect's JSON: the PpfStats counts and the seconds of each stage (all but
// `votes`, the voting's unit of work).
nlohmann::json stats_json(const pose::PpfStats& stats);

// The "hypotheses" array of detect's JSON: rank, score, votes, cluster size, T_world_object,
// T_camera_object (= T_world_camera^-1 T_world_object), T_world_object_unrefined, icp.
nlohmann::json hypotheses_json(const std::vector<pose::PoseHypothesis>& hypotheses, const Pose& T_world_camera);

// The label of one hypothesis against a scene's truth (SPEC §10.2).
struct HypothesisLabel {
  bool correct = false;                    // it took an instance with error < correct_ratio x d
  double error_mm = std::numeric_limits<double>::infinity();  // to the instance it took, else the nearest
  std::optional<size_t> gt_instance;       // index into truth.instances of the instance it took
};

// The labels of `hypotheses` (in their order; T_world_object, score), as add_truth_labels below.
std::vector<HypothesisLabel> label_hypotheses(const std::vector<ScoredPose>& hypotheses, const DetectionTruth& truth,
                                              const pose::PoseErrorMetric& metric, double diameter_mm,
                                              const DetectionProtocolConfig& protocol = {});
// Writes `labels` into out["hypotheses"] (same count, same order) and the truth fields below.
void write_truth_labels(nlohmann::json& out, const std::vector<HypothesisLabel>& labels, const DetectionTruth& truth,
                        double diameter_mm, const DetectionProtocolConfig& protocol = {});
// "ADD" or "ADD-S".
const char* error_metric_name(pose::PoseErrorKind kind);

// Labels out["hypotheses"] (SPEC §10.2, match_detections): greedy one-to-one in score order
// over all ground-truth instances (visible or not); a hypothesis is "correct" when its error to the
// instance it takes is < correct_ratio x d. Each gets "correct", "error_mm" (to the instance it
// took, else to the nearest instance; ADD or ADD-S per truth.kind) and "gt_instance" (index into
// "truth_poses", or null). Adds "truth" (the folder), "instances" ({total, visible, ...}),
// "truth_poses" ([{name, T_world_object, visible, visib_fract}]) and "error_metric".
void add_truth_labels(nlohmann::json& out, const DetectionTruth& truth, const pose::PoseErrorMetric& metric,
                      double diameter_mm, const DetectionProtocolConfig& protocol = {});

}  // namespace binfuse::eval
