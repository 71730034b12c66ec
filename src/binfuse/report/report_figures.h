// The per-scene pictures of the HTML report, from one view of a ROBI scene (the paper's Fig. 3 and
// Fig. 5): the left pattern image, the raw depth, the photometric confidence over the raw
// disparity beside its matching error (SPEC §3), the depth error against the truth, the geometric
// sigma (SPEC §5); and the sparsification curves of the confidence measures (Hu & Mordohai).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/io/robi.h"

namespace binfuse::report {

struct FigureConfig {
  int max_width_px = 560;          // images wider than this are shrunk (area averaging)
  double depth_error_max_mm = 2.0; // top of the depth-error colour scale
  double sigma_max_mm = 1.0;       // top of the sigma colour scale
};

struct ReportImage {
  std::string caption;
  std::string png;  // encoded PNG bytes
};

struct SceneFigures {
  std::string view;                  // the view shown
  std::vector<ReportImage> images;
  nlohmann::json sparsification;     // {"pixels", "error_rate", "measures": {name: {kept_fraction, error_rate, auc}}, "optimal"}
  std::vector<std::string> missing;  // what could not be made, and why
};

// Never throws for a missing part of the scene (no pattern pair, no truth): that part is listed
// in `missing` instead.
SceneFigures make_scene_figures(const io::RobiScene& scene, size_t view, const FigureConfig& config = {});

// Turbo colour map of a float image over [0, max] (saturating), black where the value is not
// finite or `valid` is 0. BGR.
cv::Mat turbo_image(const cv::Mat_<float>& values, double lo, double hi, const cv::Mat_<uint8_t>& valid = {});

}  // namespace binfuse::report
