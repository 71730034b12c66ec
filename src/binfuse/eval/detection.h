// The detection-rate protocol of SPEC §10.2 (paper §V-B, after the BOP toolkit):
//  - the instances that count in a scene are those with visib_fract >= visibility_threshold in
//    the top-centre view (0.5; 0.1 is reported too);
//  - k = their number; the estimator's top-k hypotheses (by score) are matched greedily in score
//    order, one-to-one: each hypothesis takes the still unmatched counted instance with the
//    smallest pose error, when that error is below correct_ratio x d (ADD, or ADD-S for parts with
//    rotational symmetry);
//  - detection rate = matched / k, with matched and k summed over the scenes of an object before
//    dividing.
// Also the readers of the simulator's ground truth it needs (Sim/scene.json, Sim/visibility.json).
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "binfuse/core/pose.h"
#include "binfuse/io/robi.h"
#include "binfuse/pose/pose_error.h"

namespace binfuse::eval {

struct DetectionProtocolConfig {
  double visibility_threshold = 0.5;  // instances with visib_fract >= this count (0.1 reported too)
  double correct_ratio = 0.1;         // correct when error < 0.1 d
  void validate(const std::string& where) const;
};

struct GroundTruthInstance {
  std::string name;                     // "Object_3"
  Pose T_world_object = Pose::Identity();
  double visib_fract = 1.0;             // in the top-centre view
};

struct ScoredPose {
  Pose T_world_object = Pose::Identity();
  double score = 0.0;
};

struct SceneMatch {
  int counted = 0;  // k
  int matched = 0;
  // For each of the top-k hypotheses (in score order): the index into the instances it matched,
  // or -1, and its smallest error to a counted instance (mm; infinity when none counts).
  std::vector<int> matched_instance;
  std::vector<double> best_error_mm;
};

// Greedy one-to-one matching as described above. Hypotheses need not be sorted (they are ranked
// by score here, ties in input order).
SceneMatch match_detections(std::span<const ScoredPose> hypotheses,
                            std::span<const GroundTruthInstance> instances,
                            const pose::PoseErrorMetric& metric, pose::PoseErrorKind kind,
                            double diameter_mm, const DetectionProtocolConfig& config = {});

// Matched and counted instances summed over scenes.
struct DetectionTally {
  long matched = 0;
  long instances = 0;
  void add(const SceneMatch& m) {
    matched += m.matched;
    instances += m.counted;
  }
  void add(const DetectionTally& t) {
    matched += t.matched;
    instances += t.instances;
  }
  // Percent; NaN when no instance counted.
  double rate_percent() const;
};

// The simulator's top-centre view name (Sim/scene.json "top_centre_view"). Throws binfuse::Error
// naming the file when the scene has no Sim/ extras or the entry is missing.
std::string top_centre_view(const std::filesystem::path& scene_dir);
// Index of that view in scene.views; for a real ROBI scene (no Sim/) the view whose optical axis
// points most nearly straight down (world -z), the first on ties.
size_t top_centre_view_index(const io::RobiScene& scene);

// Every GT_world2obj.json object with its visib_fract in `view` from Sim/visibility.json. Throws
// binfuse::Error naming the file when it is missing or lacks the view or an object.
std::vector<GroundTruthInstance> read_ground_truth_instances(const io::RobiScene& scene,
                                                             const std::string& view);

// ADD for parts without rotational symmetry, ADD-S otherwise, from Sim/scene.json
// "part"/"symmetry" ("none" | "discrete" | "continuous"); ADD when absent.
pose::PoseErrorKind error_kind_of(const io::RobiScene& scene);

}  // namespace binfuse::eval
