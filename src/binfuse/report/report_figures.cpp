#include "binfuse/report/report_figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "binfuse/core/error.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/io/image_codec.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/confidence_figure.h"
#include "binfuse/stereo/sparsification.h"
#include "binfuse/stereo/inlier_training.h"

namespace binfuse::report {

cv::Mat turbo_image(const cv::Mat_<float>& values, double lo, double hi, const cv::Mat_<uint8_t>& valid) {
  cv::Mat_<uint8_t> scaled(values.size(), uint8_t{0});
  cv::Mat_<uint8_t> mask(values.size(), uint8_t{0});
  const double span = hi > lo ? hi - lo : 1.0;
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x) {
      const float v = values(y, x);
      if (!std::isfinite(v) || (!valid.empty() && valid(y, x) == 0)) continue;
      scaled(y, x) = cv::saturate_cast<uint8_t>((v - lo) / span * 255.0);
      mask(y, x) = 255;
    }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), mask == 0);
  return colour;
}

namespace {

std::string encode_png(const cv::Mat& image, int max_width) {
  cv::Mat shown = image;
  if (image.cols > max_width) {
    const double f = static_cast<double>(max_width) / image.cols;
    cv::resize(image, shown, cv::Size(), f, f, cv::INTER_AREA);
  }
  const std::vector<uint8_t> bytes = io::encode_png(shown, "binfuse report");
  return {bytes.begin(), bytes.end()};
}

nlohmann::json curve_json(const stereo::SparsificationCurve& c) {
  return {{"kept_fraction", c.kept_fraction}, {"error_rate", c.error_rate}, {"auc", c.auc}};
}

}  // namespace

SceneFigures make_scene_figures(const io::RobiScene& scene, size_t view, const FigureConfig& config) {
  SceneFigures f;
  require(view < scene.views.size(), "no such view", scene.scene_dir.string(), "pick a view of Ensenso/list.txt");
  f.view = scene.views[view].name;
  const auto note = [&](const std::string& what, const std::exception& e) {
    f.missing.push_back(fmt::format("{} {}: {}: {}", scene.object_name, f.view, what, e.what()));
  };
  DepthImage depth;
  try {
    depth = scene.load_depth(view);
  } catch (const std::exception& e) {
    note("raw depth", e);
    return f;
  }
  cv::Mat_<uint8_t> has_depth(depth.size(), uint8_t{0});
  std::vector<float> valid;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (std::isfinite(depth(y, x)) && depth(y, x) > 0.0f) {
        has_depth(y, x) = 1;
        valid.push_back(depth(y, x));
      }
  std::optional<GrayImage> left, right;
  if (scene.views[view].has_pattern) {
    try {
      auto pair = scene.load_pattern_pair(view);
      left = pair.first;
      right = pair.second;
      f.images.push_back({"Left pattern image (" + f.view + ")", encode_png(*left, config.max_width_px)});
    } catch (const std::exception& e) {
      note("pattern pair", e);
    }
  } else {
    f.missing.push_back(fmt::format("{} {}: no StereoPattern pair: no pattern image, no confidence", scene.object_name,
                                    f.view));
  }
  if (!valid.empty()) {
    std::sort(valid.begin(), valid.end());
    const double lo = valid[valid.size() / 50], hi = valid[valid.size() - 1 - valid.size() / 50];
    f.images.push_back({fmt::format("Raw depth, {:.0f} (blue) to {:.0f} mm (red); black: none", lo, hi),
                        encode_png(turbo_image(depth, lo, hi, has_depth), config.max_width_px)});
  } else {
    f.missing.push_back(fmt::format("{} {}: the raw depth is empty", scene.object_name, f.view));
  }
  DepthImage truth;
  try {
    truth = stereo::load_truth_depth(scene, view, stereo::TruthDepth::automatic);
  } catch (const std::exception& e) {
    note("truth depth", e);
  }
  if (left && right && !valid.empty()) {
    try {
      const FloatImage shifts = stereo::shifts_from_depth(depth, scene.rig);
      const stereo::ConfidenceConfig cc;
      const stereo::ShiftRange range = stereo::shift_range_of(shifts, cc.shift_margin_px);
      stereo::ConfidenceConfig config_lr = cc;
      config_lr.left_right_baseline = !truth.empty();
      const auto maps = stereo::compute_confidence(*left, *right, shifts, range, config_lr);
      FloatImage error;
      if (!truth.empty()) error = stereo::shift_error(shifts, stereo::shifts_from_depth(truth, scene.rig));
      f.images.push_back({truth.empty() ? "Photometric confidence C over the raw disparity (red high, blue low)"
                                        : "Photometric confidence C over the raw disparity | matching error "
                                          "(red: confident / small error, blue: not / large, up to 3 px)",
                          encode_png(stereo::render_confidence_figure(shifts, maps.confidence, error),
                                     2 * config.max_width_px)});
      if (!truth.empty()) {
        const auto e = stereo::evaluate_confidence_maps(maps, shifts, stereo::shifts_from_depth(truth, scene.rig), {});
        nlohmann::json s = {{"pixels", e.pixels}, {"error_rate", e.error_rate}, {"optimal_auc", e.optimal_auc}};
        for (const auto& m : e.measures) s["measures"][m.name] = curve_json(m.sparsification.curve);
        if (!e.measures.empty()) s["optimal"] = curve_json(e.measures.front().sparsification.optimal);
        f.sparsification = s;
      }
    } catch (const std::exception& e) {
      note("photometric confidence", e);
    }
  }
  if (!truth.empty() && !valid.empty()) {
    cv::Mat_<float> err(depth.size(), std::numeric_limits<float>::quiet_NaN());
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x)
        if (has_depth(y, x) && std::isfinite(truth(y, x)) && truth(y, x) > 0.0f)
          err(y, x) = std::abs(depth(y, x) - truth(y, x));
    f.images.push_back({fmt::format("Depth error |raw - truth|, 0 (blue) to {:.1f} mm (red); black: no depth or no truth",
                                    config.depth_error_max_mm),
                        encode_png(turbo_image(err, 0.0, config.depth_error_max_mm), config.max_width_px)});
  }
  if (!valid.empty()) {
    try {
      const auto u = geometry::geometric_uncertainty(depth, scene.rig.left);
      const cv::Mat has_sigma_expr = u.sigma_mm > 0.0f;
      const cv::Mat_<uint8_t> has_sigma(has_sigma_expr);
      f.images.push_back({fmt::format("Geometric uncertainty sigma, 0 (blue) to {:.1f} mm (red); black: no estimate",
                                      config.sigma_max_mm),
                          encode_png(turbo_image(u.sigma_mm, 0.0, config.sigma_max_mm, has_sigma),
                                     config.max_width_px)});
    } catch (const std::exception& e) {
      note("geometric sigma", e);
    }
  }
  return f;
}

}  // namespace binfuse::report
