// Pictures of the photometric confidence as the paper's Fig. 3a (issue 4, item 6): left, the
// confidence overlaid on the disparity map; right, the matching error map. Red = high confidence
// (low error), blue = low confidence (high error), black = no value; a colour bar at the right.
#pragma once

#include <opencv2/core.hpp>

#include "binfuse/core/image.h"

namespace binfuse::stereo {

struct ConfidenceFigureConfig {
  double error_max_px = 3.0;  // errors at or above this are fully blue
  int bar_width_px = 16;
};

// shifts: the assigned (raw) shifts; confidence in [0, 1]; error: |shift error| px (an empty
// matrix leaves the right panel out). Returns a BGR image: [overlay | error | colour bar].
cv::Mat_<cv::Vec3b> render_confidence_figure(const FloatImage& shifts, const FloatImage& confidence,
                                             const FloatImage& error,
                                             const ConfidenceFigureConfig& config = {});

// Colour of a value t in [0, 1] on the blue (0) -> red (1) scale used by the figure (OpenCV's
// JET colour map); exposed for tests.
cv::Vec3b confidence_colour(double t);

}  // namespace binfuse::stereo
