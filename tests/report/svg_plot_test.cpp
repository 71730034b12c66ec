// The report's SVG plots and escaping against hand-worked cases: tick steps of 1, 2, 5 x 10^k,
// series mapped linearly onto the axes, empty plots, HTML entities.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "binfuse/report/svg_plot.h"

namespace binfuse::report {
namespace {

TEST(SvgPlot, NiceTicks) {
  EXPECT_EQ(nice_ticks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(0.0, 1.0, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0}));
  const auto t = nice_ticks(2.0, 88.0, 6);  // raw step 14.3 -> 20
  ASSERT_EQ(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.front(), 20.0);
  EXPECT_DOUBLE_EQ(t.back(), 80.0);
  const auto small = nice_ticks(0.31, 0.37, 5);  // raw 0.012 -> 0.02
  ASSERT_FALSE(small.empty());
  EXPECT_NEAR(small[1] - small[0], 0.02, 1e-12);
  EXPECT_GE(small.front(), 0.31 - 1e-12);
  EXPECT_LE(small.back(), 0.37 + 1e-12);
  EXPECT_EQ(nice_ticks(3.0, 3.0), (std::vector<double>{3.0}));
  EXPECT_TRUE(nice_ticks(std::nan(""), 1.0).empty());
}

TEST(SvgPlot, HtmlEscape) {
  EXPECT_EQ(html_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  EXPECT_EQ(html_escape("plain"), "plain");
}

TEST(SvgPlot, SeriesMapLinearlyOntoTheAxes) {
  SvgPlot p;
  p.title = "t <1>";
  p.width_px = 400;
  p.height_px = 300;
  p.legend_width_px = 100;
  // Axes: left 62, top 28, width 400 - 62 - 100 = 238, height 300 - 28 - 46 = 226.
  p.series.push_back({"line", {0, 1, 2}, {0, 5, 10}, "#f00", false});
  p.y_from_zero = true;
  const std::string svg = render_svg_plot(p);
  EXPECT_NE(svg.find("t &lt;1&gt;"), std::string::npos);  // escaped title
  const size_t at = svg.find("points=\"");
  ASSERT_NE(at, std::string::npos);
  const size_t from = at + 8, to = svg.find('"', from);
  const std::string points = svg.substr(from, to - from);
  // y range [0, 10] padded by 5 % at the top only (from zero): y = 10 -> top + 226 * 0.5 / 10.5.
  const double h = 226.0, top = 28.0;
  const double y10 = top + h - 10.0 / 10.5 * h, y5 = top + h - 5.0 / 10.5 * h;
  const std::string expected = [&] {
    char buf[200];
    std::snprintf(buf, sizeof buf, "62.0,%.1f 181.0,%.1f 300.0,%.1f ", top + h, y5, y10);
    return std::string(buf);
  }();
  EXPECT_EQ(points, expected);
}

TEST(SvgPlot, EmptyPlotSaysNoData) {
  SvgPlot p;
  p.series.push_back({"nan", {std::nan("")}, {1.0}, "#000", false});
  const std::string svg = render_svg_plot(p);
  EXPECT_NE(svg.find("no data"), std::string::npos);
  EXPECT_EQ(svg.find("polyline"), std::string::npos);
}

}  // namespace
}  // namespace binfuse::report
