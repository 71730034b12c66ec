// Photometric confidence of a raw depth / disparity map (SPEC §3, paper §III-A, eqs. 2-3).
// For each left pixel with an assigned shift s1 (SPEC §2.1: s1 = round(x_l - x_r(D))):
//   C_MLM = exp(-c(s1) / (2 sigma^2)) / sum_{s' in M u {s1}} exp(-c(s') / (2 sigma^2)),
//   C     = (NCC(s1) + 1) / 2 * C_MLM,
// with c the NCC cost of ncc_cost.h and M the local minima of the pixel's cost curve.
//
// Choices (docs/confidence.md):
//  - local minimum: an interior shift s of the range with c(s) < c(s-1) and c(s) <= c(s+1), so a
//    flat valley counts once; the two ends of the range never count (the range is artificial).
//  - scaling to [0, 1]: with s1 in the denominator C_MLM is in (0, 1] and (NCC + 1) / 2 in [0, 1],
//    so C is already in [0, 1]; it is only clamped against rounding. No per-image normalisation,
//    which would make confidences of different views incomparable (the inlier model of SPEC §4
//    needs them comparable).
//  - pixels without an assigned shift, or whose s1 lies outside the range, get NaN.
//
// The computation streams over shifts with O(1) state per pixel (previous cost, a "descending"
// flag, the running MLM denominator relative to the cost at s1, computed first) and is parallel over
// blocks of rows (oneTBB); results are identical for any thread count.
#pragma once

#include <optional>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/stereo/ncc_cost.h"

namespace binfuse::stereo {

struct ConfidenceConfig {
  int window_size_px = 7;     // NCC window (SPEC §3)
  // MLM sigma in cost units (c = 1 - NCC in [0, 2]). Default 0.2: the best AUC of C on object
  // pixels in the sweep 0.05..0.5 on the simulator's training split (docs/confidence.md).
  double mlm_sigma = 0.2;
  int shift_margin_px = 16;   // added on both sides of the assigned shifts' range
  bool left_right_baseline = false;  // also compute the left-right consistency baseline
  // Where the cost curves are evaluated. 0 (default, exact): every pixel's curve spans the whole
  // range given to compute_confidence (SPEC §3: the view's depth range, shift_range_of). > 0:
  // tiles of 8 rows x this many columns each evaluate only [min s1 - shift_margin_px, max s1 +
  // shift_margin_px] over their own pixels (within the given range), which cuts the shifts of a
  // full-resolution view 4-8x (docs/confidence.md: 64 px); C changes only where a local minimum
  // outside the tile's range mattered (measured there). Ignored with left_right_baseline (its
  // right-image winner-take-all needs whole rows).
  int tile_range_width_px = 0;
};

// Throws binfuse::Error naming the parameter unless the config is usable.
void validate(const ConfidenceConfig& config);

// Assigned (sub-pixel) shifts of a depth map in mm through the rig (SPEC §2.1):
// s = f B / Z - (cx_r - cx_l) + disparity_shift; invalid depth -> NaN.
FloatImage shifts_from_depth(const DepthImage& depth_mm, const StereoRig& rig);
// Assigned shifts of a plain disparity map: s = sign * scale * value; value 0 (or non-finite) ->
// NaN (Middlebury: scale 0.25, sign +1, since x_r = x_l - d).
FloatImage shifts_from_disparity(const cv::Mat& disparity, double scale, int sign);
// [min round(s) - margin, max round(s) + margin] over the valid shifts; empty when none is valid.
ShiftRange shift_range_of(const FloatImage& shifts, int margin_px);

struct ConfidenceMaps {
  FloatImage confidence;   // C in [0, 1]; NaN where there is no assigned shift in range
  FloatImage mlm;          // C_MLM
  FloatImage ncc;          // NCC(s1) in [-1, 1] (the "NCC alone" baseline)
  // Left-right consistency baseline (when requested): -|s1 - s_R(x - s1)| in px, s_R the
  // winner-take-all shift of the right image over the same costs; NaN where x - s1 is outside.
  FloatImage left_right;
  ShiftRange range;
  long pixels_with_shift = 0;      // pixels with a finite assigned shift
  long pixels_outside_range = 0;   // of those, s1 outside range (NaN confidence)
};

// Confidence of every left pixel with a finite assigned shift (sub-pixel, rounded to s1).
// `range` must not be empty; use shift_range_of() for the SPEC default. Throws binfuse::Error on
// bad input (sizes, window, range).
ConfidenceMaps compute_confidence(const GrayImage& left, const GrayImage& right,
                                  const FloatImage& assigned_shifts, const ShiftRange& range,
                                  const ConfidenceConfig& config);

// Direct evaluation on one cost curve (costs[i] is the cost at shift range.min_shift + i): the
// same definitions, written without streaming; for cost-curve dumps and tests.
struct CurveConfidence {
  double mlm = 0.0;
  double confidence = 0.0;
  std::vector<int> local_minima;  // shifts
};
CurveConfidence confidence_of_curve(const std::vector<float>& costs, int min_shift,
                                    int assigned_shift, double mlm_sigma);

// One pixel's cost curve over `range` (ncc_cost.h's cost_curve, config's window) with its assigned
// shift s1 = round(assigned_shifts(y, x)) (INT32_MIN when not finite) and, when s1 is in the range,
// confidence_of_curve at s1 (for `binfuse confidence --cost-curve`).
struct PixelCostCurve {
  std::vector<CostCurvePoint> curve;
  float assigned_shift = 0.0f;  // sub-pixel
  int s1 = 0;
  std::optional<CurveConfidence> confidence;  // empty when s1 is outside the range
};
PixelCostCurve pixel_cost_curve(const GrayImage& left, const GrayImage& right, const FloatImage& assigned_shifts,
                                const ShiftRange& range, int x, int y, const ConfidenceConfig& config);

}  // namespace binfuse::stereo
