// Learning the view planner's match model (nbv/match_model.h, docs/nbv.md) from simulated scenes
// against their exact truth. For every pixel_stride-th pixel of a view with exact depth
// (Sim/Exact_Depth): the true point, its normal from the exact depth map (central differences; pixels
// at a depth step are skipped), kept only when the right camera and the projector see it too
// (occlusion rays against the true meshes, eval/sensor_visibility.h: the planner checks visibility
// itself, so the model must not learn it); its incidence and specular angles; good when the raw
// depth (Ensenso/Depth) there is within good_tolerance_mm of the exact one. By default only the
// parts' pixels count (Sim/Mask).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/io/robi.h"
#include "binfuse/nbv/match_model.h"

namespace binfuse::eval {

struct MatchTrainingConfig {
  int pixel_stride = 4;          // every 4th pixel of every 4th row
  int view_stride = 1;           // every view
  double max_depth_step_mm = 2.0;  // a neighbour this much nearer or farther: an edge, skipped
  // Only pixels of the parts (Sim/Mask > 0): the plan is for the parts, and the matte bin floor,
  // most of every view, would otherwise drown their glossy behaviour in its easy matches.
  bool objects_only = true;
  void validate() const;         // Error naming the field
};

struct MatchTrainingStats {
  size_t views = 0, pixels = 0, visible = 0, good = 0;
};

// Adds one simulated scene's pixels to `model`. Throws binfuse::Error naming the scene when it is not
// simulated (no Sim/scene.json or Sim/Exact_Depth).
MatchTrainingStats add_scene_to_match_model(const io::RobiScene& scene, const MatchTrainingConfig& config,
                                            nbv::MatchModel& model);

struct MatchTraining {
  nbv::MatchModel model;  // trained_on names the scenes, strides and tolerance
  MatchTrainingStats stats;
};

// The model of these scene folders (read with io::read_robi_scene), the library behind
// `binfuse train-match-model`. Throws binfuse::Error naming the folder for an unreadable or
// non-simulated scene, or when no pixel was visible to all three eyes.
MatchTraining train_match_model(const std::vector<std::filesystem::path>& scenes, const MatchTrainingConfig& config,
                                const nbv::MatchModelConfig& model = {});

}  // namespace binfuse::eval
