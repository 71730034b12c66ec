#include "binfuse/stereo/pair_shifts.h"

#include <fmt/format.h>

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/io/image_files.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/sgbm_matcher.h"

namespace binfuse::stereo {
namespace {

FloatImage depth_shifts(const std::filesystem::path& path, const std::optional<StereoRig>& rig) {
  require(rig.has_value(), "a depth map needs the stereo rig (focal length, baseline, principal points)", "rig",
          "give the camera files of " + path.string());
  const DepthImage depth = io::read_depth_any(path, rig->depth_unit_mm);
  // Named by its file (F12): shifts_from_depth knows only "depth".
  require(depth.cols == rig->left.width && depth.rows == rig->left.height,
          fmt::format("depth image is {}x{} but the camera is {}x{}", depth.cols, depth.rows, rig->left.width,
                      rig->left.height),
          path.string(), "pass the depth map that belongs to the camera files (same size), or the camera files of this map");
  return shifts_from_depth(depth, *rig);
}

// A ground truth without one valid pixel evaluates nothing: say so naming its file (F12), instead
// of the sparsification's "no pixels to evaluate".
void require_valid_truth(const FloatImage& truth, const std::filesystem::path& path) {
  bool any = false;
  for (int y = 0; y < truth.rows && !any; ++y)
    for (int x = 0; x < truth.cols && !any; ++x) any = std::isfinite(truth(y, x));
  require(any, "the ground truth has no valid pixels (every pixel is NaN or 0)", path.string(),
          "pass the ground truth of this pair; a pixel of NaN or 0 has no truth");
}

}  // namespace

PairShifts read_pair_shifts(const GrayImage& left, const GrayImage& right, const PairShiftFiles& f,
                            int shift_margin_px) {
  PairShifts out;
  if (!f.depth.empty()) {
    out.assigned = depth_shifts(f.depth, f.rig);
  } else if (!f.disparity.empty()) {
    const cv::Mat d = io::read_disparity(f.disparity);
    require(d.size() == left.size(),
            fmt::format("disparity map is {}x{} but the images are {}x{}", d.cols, d.rows, left.cols, left.rows),
            f.disparity.string(), "pass the disparity map of this left image");
    out.assigned = shifts_from_disparity(d, f.disparity_scale, f.shift_sign);
  } else {
    require(f.range.has_value(), "matching the pair with StereoSGBM needs the range of shifts to search", "range",
            "give the smallest and the largest shift");
    out.assigned = sgbm_shifts(left, right, *f.range);
  }
  out.range = f.range ? *f.range : shift_range_of(out.assigned, shift_margin_px);
  require(!out.range.empty(), "the depth/disparity map has no valid pixel, so the shift range is empty",
          (f.depth.empty() ? f.disparity : f.depth).string(), "check the file, or give --min-shift and --max-shift");
  if (!f.gt_depth.empty()) {
    out.truth = depth_shifts(f.gt_depth, f.rig);
    require_valid_truth(out.truth, f.gt_depth);
  }
  if (!f.gt_disparity.empty()) {
    const cv::Mat d = io::read_disparity(f.gt_disparity);
    require(d.size() == left.size(), "ground-truth disparity does not fit the images", f.gt_disparity.string(),
            "pass the ground truth of this left image");
    out.truth = shifts_from_disparity(d, f.disparity_scale, f.shift_sign);
    require_valid_truth(out.truth, f.gt_disparity);
  }
  return out;
}

}  // namespace binfuse::stereo
