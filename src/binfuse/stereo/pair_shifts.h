// The assigned shifts of one rectified stereo pair (SPEC §2.1, §3) from the files a user has: a raw
// depth map with its rig, a plain disparity map, or neither (OpenCV StereoSGBM over a given range);
// the range of shifts the confidence searches; and the true shifts of a ground-truth depth or
// disparity map. The pair mode of `binfuse confidence`; a ROBI scene's views: scene_confidence.h.
#pragma once

#include <filesystem>
#include <optional>

#include "binfuse/core/image.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/stereo/ncc_cost.h"

namespace binfuse::stereo {

struct PairShiftFiles {
  // The raw shifts: `depth` (mm: 16-bit PNG x rig.depth_unit_mm, or float TIFF; needs `rig`), else
  // `disparity` (as stored, see below), else StereoSGBM over `range` (which it then needs).
  std::filesystem::path depth, disparity;
  // Ground truth, at most one (empty: none): as `depth` and `disparity`.
  std::filesystem::path gt_depth, gt_disparity;
  std::optional<StereoRig> rig;      // for depth and gt_depth
  double disparity_scale = 1.0;      // shift = shift_sign x disparity_scale x stored value
  int shift_sign = 1;                // +1: x_r = x_l - d (Middlebury), -1: x_r = x_l + d
  std::optional<ShiftRange> range;   // searched shifts; nullopt: shift_range_of(raw shifts, margin)
};

struct PairShifts {
  FloatImage assigned;  // px, NaN = no shift (shifts_from_depth / shifts_from_disparity / sgbm_shifts)
  ShiftRange range;     // never empty
  FloatImage truth;     // the true shifts; empty without ground truth
};

// Reads the raw map, then the ground truth. Throws binfuse::Error naming the file when a map does
// not fit the images (left.size()) or the raw map has no valid pixel (and no range was given), and
// naming the field (rig, range) when a depth map comes without the rig or SGBM without the range.
PairShifts read_pair_shifts(const GrayImage& left, const GrayImage& right, const PairShiftFiles& files,
                            int shift_margin_px);

}  // namespace binfuse::stereo
