// Raw depth from the pattern pair (SPEC §11 "Raw depth"): OpenCV's semi-global block matcher
// (StereoSGBM) with sub-pixel interpolation, left-right check, uniqueness test and speckle filter,
// as the camera firmware does. The rig's principal points differ (SPEC §2.1), so the shift
// s = x_l - x_r of a view can be negative: the right image is shifted by an integer offset so that
// SGBM's window [0, numDisparities) covers the view's shift range, and both images are padded on
// the left so SGBM's invalid border falls outside the picture. Depth from shift via StereoRig.
#pragma once

#include <string>

#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/sim/scene.h"

namespace binfuse::sim {

struct MatcherConfig {
  std::string mode = "sgbm";        // sgbm (5 paths), hh (8 paths) or 3way (parallel, 4 paths)
  int block_size_px = 5;            // odd, >= 1
  int p1_per_pixel = 8;             // P1 = p1_per_pixel x block_size^2 (small shift changes)
  int p2_per_pixel = 32;            // P2 = p2_per_pixel x block_size^2 (jumps)
  int uniqueness_percent = 10;      // best cost must beat the second best by this margin
  int lr_max_diff_px = 1;           // left-right consistency tolerance (disp12MaxDiff)
  int speckle_window_px = 100;      // connected regions smaller than this are removed ...
  int speckle_range_px = 1;         // ... when their shifts vary less than this
  int prefilter_cap = 31;
  // Texture test of the firmware: a left pixel whose window (refine_window_px) has a grey-value
  // standard deviation below this gets no depth (dark mirror surfaces, saturated highlights).
  double min_texture_dn = 3.0;
  // Sub-pixel refinement after SGBM (0 = off): Gauss-Newton steps minimising the zero-mean SSD
  // between the left window and the linearly interpolated right window over a continuous shift.
  // SGBM's parabola fit alone is biased towards integer shifts by about 0.1 px ("pixel locking"),
  // which at 450 mm is 0.2 mm; firmwares refine the same way.
  int refine_iterations = 3;
  int refine_window_px = 7;       // odd
  double refine_max_step_px = 1.0;  // a refinement that moves further is discarded
  void validate() const;
};

struct ShiftRange {
  int min_shift = 0;  // inclusive
  int max_shift = 0;  // inclusive
};

// Integer shifts that depths in [z_min_mm, z_max_mm] map to (widened by one pixel).
ShiftRange shift_range_for_depths(const StereoRig& rig, double z_min_mm, double z_max_mm);
// The depth range of a view: the bin volume (walls and floor up to `rim_margin_mm` above the rim)
// seen from the left camera, as a firmware's configured working volume would be.
ShiftRange shift_range_for_bin(const StereoRig& rig, const Pose& T_world_left, const BinConfig& bin,
                               double rim_margin_mm = 20.0);

// Refines the sub-pixel shifts in place (NaN = none) as described at MatcherConfig.
void refine_shifts(const GrayImage& left, const GrayImage& right, const MatcherConfig& config,
                   FloatImage& shift);

// Integer sums of the grey values and of their squares over the window x window box around every
// pixel, rows and columns beyond the border reflected as cv::boxFilter's default border
// (BORDER_REFLECT_101). Exact, so the texture test and the refinement can share them.
struct BoxSums {
  cv::Mat_<int32_t> sum, sum_sq;
};
BoxSums box_sums(const GrayImage& image, int window);
// The same into given images (created when their size differs).
void box_sums_into(const GrayImage& image, int window, cv::Mat_<int32_t>& sum, cv::Mat_<int32_t>& sum_sq);

// The firmware's texture test (MatcherConfig::min_texture_dn): 255 where the grey-value variance
// of the window, from the box-filtered moments in float as cv::boxFilter gives them, is below
// min_texture_dn^2.
cv::Mat_<uint8_t> textureless_mask(const BoxSums& sums, int window, double min_texture_dn);

// Raw depth (mm along the optical axis, 0 = no match) of the left image. `shift_out`, when given,
// receives the sub-pixel shift per pixel (NaN = none).
DepthImage match_depth(const GrayImage& left, const GrayImage& right, const StereoRig& rig,
                       const ShiftRange& range, const MatcherConfig& config,
                       FloatImage* shift_out = nullptr);

}  // namespace binfuse::sim
