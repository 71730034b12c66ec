#include "binfuse/eval/line_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::eval {

namespace {

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over `range`.
double tick_step(double range, int count) {
  const double raw = range / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10.0 * p;
}

const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};

}  // namespace

void write_line_plot(const std::filesystem::path& path, const std::vector<PlotSeries>& series, const PlotConfig& config) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
      }
  require(std::isfinite(x0), "the plot has no data points", path.string(), "check the results it is drawn from");
  if (config.y_from_zero) y0 = std::min(0.0, y0);
  if (x1 <= x0) x1 = x0 + 1.0;
  if (y1 <= y0) y1 = y0 + 1.0;
  const double ys = tick_step(y1 - y0, 5), xs = tick_step(x1 - x0, 8);
  y1 = std::ceil(y1 / ys) * ys;
  y0 = std::floor(y0 / ys) * ys;

  cv::Mat img(config.height_px, config.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 56, bottom = 50;
  const int w = config.width_px - left - right, h = config.height_px - top - bottom;
  auto px = [&](double x, double y) {
    return cv::Point(left + static_cast<int>(std::lround((x - x0) / (x1 - x0) * w)),
                     top + h - static_cast<int>(std::lround((y - y0) / (y1 - y0) * h)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (double y = y0; y <= y1 + 1e-9 * ys; y += ys) {
    cv::line(img, px(x0, y), px(x1, y), grey, 1);
    cv::putText(img, fmt::format("{:g}", std::abs(y) < 1e-12 ? 0.0 : y), px(x0, y) + cv::Point(-60, 5), font, 0.45, black, 1, cv::LINE_AA);
  }
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    cv::line(img, px(x, y0), px(x, y0) + cv::Point(0, 5), black, 1);
    cv::putText(img, fmt::format("{:g}", x), px(x, y0) + cv::Point(-10, 20), font, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(x0, y1), px(x1, y0), black, 1);
  cv::putText(img, config.title, {left, 22}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, config.x_label, {left + w / 2 - 40, config.height_px - 10}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, config.y_label, {8, top - 10}, font, 0.45, black, 1, cv::LINE_AA);
  const auto colour_of = [&](size_t k) {
    const size_t c = series[k].colour >= 0 ? static_cast<size_t>(series[k].colour) : k;
    return kColours[c % std::size(kColours)];
  };
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar colour = colour_of(k);
    std::vector<cv::Point> points;
    for (size_t i = 0; i < std::min(series[k].x.size(), series[k].y.size()); ++i)
      if (std::isfinite(series[k].x[i]) && std::isfinite(series[k].y[i])) points.push_back(px(series[k].x[i], series[k].y[i]));
    if (points.size() > 1) cv::polylines(img, points, false, colour, 2, cv::LINE_AA);
    for (const auto& p : points) cv::circle(img, p, 3, colour, cv::FILLED, cv::LINE_AA);
  }
  // Legend in the upper (or lower) right, on white so that it stays readable over the curves.
  // As wide as its longest name (at least 154 px), so that no name runs past the image's edge.
  const int box_h = 8 + 18 * static_cast<int>(series.size());
  int box_w = 154;
  for (const auto& s : series) {
    int baseline = 0;
    box_w = std::max(box_w, 48 + cv::getTextSize(s.name, font, 0.45, 1, &baseline).width);
  }
  box_w = std::min(box_w, w - 8);
  const cv::Rect box(left + w - box_w - 4, config.legend_bottom ? top + h - 4 - box_h : top + 4, box_w, box_h);
  cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, box, grey, 1);
  int legend_y = box.y + 18;
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar colour = colour_of(k);
    cv::line(img, {box.x + 8, legend_y - 4}, {box.x + 33, legend_y - 4}, colour, 2, cv::LINE_AA);
    cv::putText(img, series[k].name, {box.x + 40, legend_y}, font, 0.45, black, 1, cv::LINE_AA);
    legend_y += 18;
  }
  io::write_bytes_atomically(path, io::encode_png(img, path.string()));
}

}  // namespace binfuse::eval
