// A raw disparity for plain rectified pairs that come without one (Middlebury evaluation,
// benchmarks): OpenCV's StereoSGBM (MODE_SGBM) over a shift range, returned as sub-pixel shifts
// s = x_l - x_r with NaN where SGBM gives no match. Not part of the paper's method; it plays the
// role of the camera's firmware matcher (SPEC §11 allows StereoSGBM as that engine).
#pragma once

#include "binfuse/core/image.h"
#include "binfuse/stereo/ncc_cost.h"

namespace binfuse::stereo {

struct SgbmConfig {
  int block_size_px = 5;        // SGBM matching block (odd)
  int uniqueness_ratio = 0;     // percent; 0 = off (raw matches, errors included)
  int disp12_max_diff_px = -1;  // left-right check; -1 = off
  int speckle_window_px = 0;    // speckle filter; 0 = off
  int speckle_range_px = 2;
};

// Shifts are searched over [range.min_shift, range.min_shift + 16 k - 1] (SGBM needs a multiple of
// 16 disparities, the range is widened upwards); results outside `range` become NaN.
FloatImage sgbm_shifts(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                       const SgbmConfig& config = {});

}  // namespace binfuse::stereo
