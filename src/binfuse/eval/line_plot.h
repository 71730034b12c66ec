// A small line-plot writer (PNG via OpenCV) for the convergence curves and threshold sweeps in the
// docs: axes with ticks, one coloured polyline with markers per series, and a legend.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace binfuse::eval {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite y values are skipped
  int colour = -1;           // index into the palette; -1: the series' position
};

struct PlotConfig {
  std::string title, x_label, y_label;
  int width_px = 720, height_px = 440;
  bool y_from_zero = true;
  bool legend_bottom = false;  // the legend in the lower right corner (for rising curves) instead of the upper right
};

// Writes the plot atomically. Throws binfuse::Error naming the file when no series has a point or
// the file cannot be written.
void write_line_plot(const std::filesystem::path& path, const std::vector<PlotSeries>& series, const PlotConfig& config);

}  // namespace binfuse::eval
