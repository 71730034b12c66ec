#include "binfuse/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace binfuse::report {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || target < 1) return ticks;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 0.0) {
    ticks.push_back(lo);
    return ticks;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + step * 1e-9; t += step) ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

namespace {

std::string tick_label(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", v, std::clamp(decimals, 0, 6));
}

}  // namespace

std::string render_svg_plot(const SvgPlot& p) {
  const double left = 62, right = p.legend_width_px, top = 28, bottom = 46;
  const double w = p.width_px - left - right, h = p.height_px - top - bottom;
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : p.series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
    }
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n<text x=\"{}\" y=\"16\" font-size=\"13\" font-weight=\"bold\">{}"
      "</text>\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fff\" stroke=\"#888\"/>\n",
      p.width_px, p.height_px, p.width_px, p.height_px, left, html_escape(p.title), left, top, w, h);
  if (!std::isfinite(xlo)) {
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"#888\">no data</text>\n</svg>\n",
                       left + w / 2, top + h / 2);
    return svg;
  }
  if (p.y_from_zero) ylo = std::min(ylo, 0.0);
  if (xhi - xlo <= 0.0) { xlo -= 0.5; xhi += 0.5; }
  if (yhi - ylo <= 0.0) { const double d = std::max(1e-6, std::abs(yhi) * 0.1); ylo -= d; yhi += d; }
  const double ypad = (yhi - ylo) * 0.05;
  yhi += ypad;
  if (!(p.y_from_zero && ylo == 0.0)) ylo -= ypad;
  const auto X = [&](double x) { return left + (x - xlo) / (xhi - xlo) * w; };
  const auto Y = [&](double y) { return top + h - (y - ylo) / (yhi - ylo) * h; };
  const auto xt = nice_ticks(xlo, xhi, 6), yt = nice_ticks(ylo, yhi, 5);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : xt)
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#eee\"/><text x=\"{0:.1f}\" "
                       "y=\"{3}\" text-anchor=\"middle\">{4}</text>\n",
                       X(t), top, top + h, top + h + 14, tick_label(t, xstep));
  for (const double t : yt)
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#eee\"/><text x=\"{3}\" "
                       "y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
                       left, Y(t), left + w, left - 5, Y(t) + 4, tick_label(t, ystep));
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", left + w / 2, p.height_px - 10,
                     html_escape(p.x_label));
  svg += fmt::format("<text transform=\"translate(14 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                     top + h / 2, html_escape(p.y_label));
  for (size_t k = 0; k < p.series.size(); ++k) {
    const auto& s = p.series[k];
    std::string points, markers;
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      points += fmt::format("{:.1f},{:.1f} ", X(s.x[i]), Y(s.y[i]));
      markers += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.2\" fill=\"{}\"/>", X(s.x[i]), Y(s.y[i]),
                             s.colour);
    }
    svg += fmt::format("<polyline class=\"series\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"{} points=\"{}\"/>{}\n",
                       s.colour, s.dashed ? " stroke-dasharray=\"5 3\"" : "", points, markers);
    const double ly = top + 10 + 16.0 * static_cast<double>(k);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"{4}/>"
                       "<text x=\"{5}\" y=\"{6}\">{7}</text>\n",
                       left + w + 10, ly, left + w + 30, s.colour, s.dashed ? " stroke-dasharray=\"5 3\"" : "",
                       left + w + 35, ly + 4, html_escape(s.name));
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace binfuse::report
