// Training of the confidence -> inlier probability model of SPEC §4 from data with ground truth
// (the loop behind `binfuse train-inlier-model` and bench-recon's train phase):
//   - ROBI scene folders (real or simulated): every view with a stereo pattern pair and a
//     ground-truth depth; labels from the raw depth's shifts against the truth's shifts;
//   - Middlebury-style pair folders (im2.png, im6.png, disp2.png): raw shifts from StereoSGBM over
//     [0, middlebury_max_shift], labels from the ground-truth disparity / 4.
// One histogram pools the labelled pixels of all inputs; InlierModel::train turns it into the model.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/io/robi.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::stereo {

// Which depth map of a ROBI view is the ground truth of the labels.
enum class TruthDepth {
  automatic,  // the simulator's Sim/Exact_Depth when present, else GT_Depth_Raw
  exact,      // Sim/Exact_Depth (ray-cast; simulated scenes only)
  sprayed,    // GT_Depth_Raw (the sprayed scan, as for real ROBI data)
};
// "auto" | "exact" | "sprayed"; Error naming `where` otherwise.
TruthDepth truth_depth_from_string(const std::string& name, const std::string& where);
std::string to_string(TruthDepth truth);

// Ground-truth depth of view `view` of a ROBI scene; empty when the view has none (automatic,
// sprayed). Throws binfuse::Error when `exact` is asked of a scene that has no Sim/Exact_Depth.
DepthImage load_truth_depth(const io::RobiScene& scene, size_t view, TruthDepth truth);

// True when dir holds a Middlebury pair: im2.png, im6.png and disp2.png.
bool looks_like_middlebury_pair(const std::filesystem::path& dir);

struct InlierTrainingConfig {
  std::vector<std::filesystem::path> inputs;          // ROBI scene folders and / or Middlebury pair folders
  std::optional<std::filesystem::path> camera_dir;    // ROBI: camera files when <root>/cam has none
  TruthDepth truth = TruthDepth::automatic;           // ROBI: which depth labels the pixels
  int middlebury_max_shift = 63;                      // Middlebury: SGBM searches shifts [0, this]
  InlierModelConfig model;                            // histogram bins, inlier threshold, smoothing
  ConfidenceConfig confidence;                        // NCC window, MLM sigma, shift margin

  // Throws binfuse::Error naming the field when a value is unusable.
  void validate() const;
};

struct InlierTrainingInputUse {
  std::filesystem::path input;  // absolute, normalised
  size_t views = 0;             // views that gave labelled pixels (0: none had a pattern pair and truth)
};

struct InlierTraining {
  InlierModel model;                          // trained_on() records the inputs and the settings
  size_t views = 0;                           // views used over all inputs
  uint64_t labelled_pixels = 0;               // pixels in the histogram
  std::vector<InlierTrainingInputUse> inputs; // per input, in the given order
};

// Trains the model; the caller saves it (InlierModel::save writes atomically). Throws
// binfuse::Error naming the input for a folder that is neither a ROBI scene nor a Middlebury pair,
// and when no view has ground truth or the pixels hold no inlier or no outlier.
InlierTraining train_inlier_model(const InlierTrainingConfig& config);

}  // namespace binfuse::stereo
