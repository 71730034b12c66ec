// The confidence pipeline of one rectified stereo pair (SPEC §3, §4; the pair mode of `binfuse
// confidence`): the images, the assigned and true shifts (pair_shifts.h), optionally one pixel's
// cost curve, the confidence maps, the inlier probability of a model, the evaluation against ground
// truth (sparsification AUC) and the Fig. 3a-style picture. Every input is read and every result
// computed before the caller writes anything (docs/reliability.md F1). A ROBI scene's views:
// scene_confidence.h.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/pair_shifts.h"
#include "binfuse/stereo/sparsification.h"

namespace binfuse::stereo {

struct PairConfidenceRequest {
  std::filesystem::path left, right;   // rectified pattern images; colour is converted to grey
  // The raw and true shifts' files. Without `files.rig`, the rig is read from `camera` (a folder
  // with Ensenso_*.yml or the left camera's YAML, with `right_camera`) when a depth map needs it.
  PairShiftFiles files;
  std::filesystem::path camera, right_camera;
  std::optional<cv::Point> cost_curve_pixel;  // (x, y): also that pixel's cost curve
  std::string model;                   // inlier model JSON, "builtin", or empty (no probability)
  bool evaluate = false;               // evaluation against the ground truth (with the left-right baseline)
  bool figure = false;                 // render the Fig. 3a-style picture
  ConfidenceConfig config;
};

struct PairConfidence {
  PairShifts shifts;
  std::optional<PixelCostCurve> cost_curve;   // with cost_curve_pixel
  ConfidenceMaps maps;
  FloatImage probability;                     // inlier probability; empty without a model
  std::optional<ConfidenceEvaluation> evaluation;
  cv::Mat figure;                             // empty unless requested
};

// Throws binfuse::Error as read_gray_image, read_rig, read_pair_shifts, InlierModel::load,
// pixel_cost_curve, compute_confidence and evaluate_confidence_maps do; `evaluate` without ground
// truth names "gt_depth / gt_disparity".
PairConfidence pair_confidence(const PairConfidenceRequest& request);

}  // namespace binfuse::stereo
