#include "binfuse/stereo/sgbm_matcher.h"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "binfuse/core/error.h"

namespace binfuse::stereo {

FloatImage sgbm_shifts(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                       const SgbmConfig& config) {
  validate_ncc_inputs(left, right, range, NccConfig{3});
  require(config.block_size_px % 2 == 1 && config.block_size_px >= 1 && config.block_size_px <= 31,
          "SGBM block size must be odd, 1..31", "block_size_px", "use e.g. 5");
  const int disparities = (range.count() + 15) / 16 * 16;
  const int b = config.block_size_px;
  auto sgbm = cv::StereoSGBM::create(range.min_shift, disparities, b, 8 * b * b, 32 * b * b,
                                     config.disp12_max_diff_px, 0, config.uniqueness_ratio,
                                     config.speckle_window_px, config.speckle_range_px,
                                     cv::StereoSGBM::MODE_SGBM);
  cv::Mat fixed;
  sgbm->compute(left, right, fixed);
  FloatImage shifts(left.size(), std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < fixed.rows; ++y)
    for (int x = 0; x < fixed.cols; ++x) {
      const int v = fixed.at<int16_t>(y, x);
      if (v < range.min_shift * 16) continue;  // SGBM's "no match" is (min - 1) * 16
      const float s = static_cast<float>(v) / 16.0f;
      if (range.contains(static_cast<int>(std::lround(s)))) shifts(y, x) = s;
    }
  return shifts;
}

}  // namespace binfuse::stereo
