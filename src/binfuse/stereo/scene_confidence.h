// Confidence of every view of a ROBI scene (the scene mode of `binfuse confidence`): per view the
// photometric confidence of its StereoPattern pair and raw depth (SPEC §3), and, where the view has
// ground-truth depth, the evaluation of the measures (sparsification, sparsification.h); the views
// with ground truth pooled into one evaluation, and per material when the simulator's material map
// says which pixel is which.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/io/robi.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_training.h"
#include "binfuse/stereo/sparsification.h"

namespace binfuse::stereo {

struct SceneConfidenceConfig {
  ConfidenceConfig confidence;  // left_right_baseline is set per view (on where there is truth)
  TruthDepth truth = TruthDepth::automatic;
  SparsificationConfig sparsification;
};

struct ViewConfidence {
  size_t view = 0;  // index into scene.views
  std::string name;
  ShiftRange range;  // shift_range_of the raw depth's shifts
  long pixels = 0;   // pixels with an assigned shift
  std::optional<ConfidenceEvaluation> evaluation;  // when the view has ground-truth depth
};

struct MaterialConfidence {
  std::string material;
  ConfidenceEvaluation evaluation;
};

struct SceneConfidence {
  std::string scene;          // scene.scene_dir
  size_t scene_views = 0;     // views in the scene (computed or skipped)
  std::vector<ViewConfidence> views;           // computed views, in scene order
  std::optional<ConfidenceEvaluation> pooled;  // all views with ground truth together
  std::vector<MaterialConfidence> materials;   // per material id order; materials without pixels left out
};

// Called once per computed view with its maps, before the next view is computed.
using ViewConfidenceCallback = std::function<void(const ViewConfidence&, const ConfidenceMaps&)>;

// Views without a StereoPattern pair or without valid depth are skipped with a warning. Throws
// binfuse::Error naming the scene folder when no view could be computed.
SceneConfidence scene_confidence(const io::RobiScene& scene, const SceneConfidenceConfig& config,
                                 const ViewConfidenceCallback& on_view = {});

// "<pixels> pixels, error rate (random AUC) ..., optimal AUC ..., <measure> AUC ..." (4 decimals).
std::string summary(const ConfidenceEvaluation& evaluation);

// confidence_report.json: the settings, each view's shift range, pixels and evaluation, and the
// pooled evaluations ("pooled": {"all", "materials": {name: ...}}).
std::string to_json(const SceneConfidence& result, const SceneConfidenceConfig& config);

}  // namespace binfuse::stereo
