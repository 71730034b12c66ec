// eval/line_plot: the legend holds its longest name inside the image (the convergence plots'
// "PSDF, constant pi (ablation)" ran past the right edge while the box was a fixed 154 px).
#include "binfuse/eval/line_plot.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"

namespace binfuse::eval {
namespace {

// The columns right of the plot frame (which ends 20 px before the image's edge; the legend box 4 px
// inside it) are white in the legend's rows: no letter of a name lies there.
TEST(LinePlot, TheLegendIsAsWideAsItsLongestName) {
  test::TempDir dir;
  const std::vector<PlotSeries> series = {{"short", {1, 2, 3}, {1, 2, 1}},
                                          {"a much longer series name (ablation, constant pi)", {1, 2, 3}, {2, 1, 2}}};
  const auto path = dir.path() / "plot.png";
  write_line_plot(path, series, {"title", "x", "y", 720, 440, true, false});
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(img.cols, 720);
  int dark_right_of_box = 0, dark_in_box = 0;
  for (int y = 56 + 4; y < 56 + 4 + 8 + 18 * 2; ++y) {
    for (int x = 720 - 20 + 2; x < 720; ++x) dark_right_of_box += img.at<uint8_t>(y, x) < 128;
    for (int x = 0; x < 720 - 20 - 4; ++x) dark_in_box += img.at<uint8_t>(y, x) < 128;
  }
  EXPECT_EQ(dark_right_of_box, 0) << "a legend name runs past the box";
  EXPECT_GT(dark_in_box, 100) << "the legend's text is missing";
}

}  // namespace
}  // namespace binfuse::eval
