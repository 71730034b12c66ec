#include "binfuse/stereo/confidence_figure.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "binfuse/core/error.h"

namespace binfuse::stereo {

cv::Vec3b confidence_colour(double t) {
  const double v = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  cv::Mat_<uint8_t> in(1, 1, static_cast<uint8_t>(std::lround(v * 255.0)));
  cv::Mat out;
  cv::applyColorMap(in, out, cv::COLORMAP_JET);
  return out.at<cv::Vec3b>(0, 0);
}

cv::Mat_<cv::Vec3b> render_confidence_figure(const FloatImage& shifts, const FloatImage& confidence,
                                             const FloatImage& error,
                                             const ConfidenceFigureConfig& config) {
  require(!shifts.empty() && shifts.size() == confidence.size() &&
              (error.empty() || error.size() == shifts.size()),
          "shift, confidence and error maps must be non-empty and of one size", "figure",
          "pass the maps of one view");
  require(config.error_max_px > 0.0, "error_max_px must be positive", "figure", "use e.g. 3");
  // Disparity brightness: near (large shift) bright, normalised over the valid shifts.
  double lo = 1e300, hi = -1e300;
  for (int y = 0; y < shifts.rows; ++y)
    for (int x = 0; x < shifts.cols; ++x)
      if (std::isfinite(shifts(y, x))) {
        lo = std::min(lo, double(shifts(y, x)));
        hi = std::max(hi, double(shifts(y, x)));
      }
  const double span = hi > lo ? hi - lo : 1.0;
  std::vector<cv::Vec3b> lut(256);
  for (int i = 0; i < 256; ++i) lut[static_cast<size_t>(i)] = confidence_colour(i / 255.0);
  auto colour = [&](double t) {
    return lut[static_cast<size_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0))];
  };
  const int w = shifts.cols, h = shifts.rows;
  const int panels = error.empty() ? 1 : 2;
  const int gap = 4;
  cv::Mat_<cv::Vec3b> fig(h, panels * (w + gap) + config.bar_width_px, cv::Vec3b(255, 255, 255));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float s = shifts(y, x), c = confidence(y, x);
      if (std::isfinite(s) && std::isfinite(c)) {
        // Overlay: confidence colour scaled by the disparity's brightness (0.35 .. 1).
        const double b = 0.35 + 0.65 * (s - lo) / span;
        const cv::Vec3b col = colour(c);
        fig(y, x) = cv::Vec3b(static_cast<uint8_t>(col[0] * b), static_cast<uint8_t>(col[1] * b),
                              static_cast<uint8_t>(col[2] * b));
      } else {
        fig(y, x) = cv::Vec3b(0, 0, 0);
      }
      if (panels == 2) {
        const float e = error(y, x);
        fig(y, x + w + gap) = std::isfinite(e) && std::isfinite(s)
                                  ? colour(1.0 - std::min(1.0, std::abs(e) / config.error_max_px))
                                  : cv::Vec3b(0, 0, 0);
      }
    }
  // Colour bar: red (1) at the top, blue (0) at the bottom.
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b col = colour(1.0 - static_cast<double>(y) / std::max(1, h - 1));
    for (int x = panels * (w + gap); x < fig.cols; ++x) fig(y, x) = col;
  }
  return fig;
}

}  // namespace binfuse::stereo
