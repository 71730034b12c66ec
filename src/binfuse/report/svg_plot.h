// Line plots as inline SVG for the HTML report (convergence, Fig. 8; sparsification curves):
// text, no scripts, so they show in any browser and in the report without its viewer bundle.
#pragma once

#include <string>
#include <vector>

namespace binfuse::report {

struct SvgSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points are skipped
  std::string colour;        // CSS colour
  bool dashed = false;
};

struct SvgPlot {
  std::string title, x_label, y_label;
  std::vector<SvgSeries> series;
  int width_px = 520, height_px = 320;
  int legend_width_px = 150;  // right of the axes
  bool y_from_zero = false;  // include 0 in the y range
};

// Axes with ticks at "nice" steps, one polyline with point markers per series, a legend. An
// empty plot (no finite point) draws the frame with "no data".
std::string render_svg_plot(const SvgPlot& plot);

// Ticks covering [lo, hi] at 1, 2 or 5 x 10^k steps (about `target` of them); exposed for tests.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// &, <, >, " and ' as HTML entities.
std::string html_escape(const std::string& text);

}  // namespace binfuse::report
