#include "binfuse/stereo/confidence_figure.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::stereo {
namespace {

TEST(ConfidenceFigure, RedIsHighConfidenceBlueIsLowBlackIsMissing) {
  const cv::Vec3b red = confidence_colour(1.0), blue = confidence_colour(0.0);
  EXPECT_GT(red[2], 100);  // BGR: strong red, little blue
  EXPECT_LT(red[0], 30);
  EXPECT_GT(blue[0], 100);
  EXPECT_LT(blue[2], 30);

  FloatImage shifts(2, 3, 10.0f), conf(2, 3), err(2, 3);
  conf << 1.0f, 0.0f, NAN, 1.0f, 1.0f, 1.0f;
  err << 0.0f, 5.0f, 0.0f, NAN, 0.0f, 0.0f;
  shifts(1, 2) = NAN;
  const auto fig = render_confidence_figure(shifts, conf, err, {3.0, 2});
  ASSERT_EQ(fig.rows, 2);
  ASSERT_EQ(fig.cols, 2 * (3 + 4) + 2);
  // All valid shifts equal: brightness 0.35 of the colour.
  EXPECT_EQ(fig(0, 0)[2], static_cast<uint8_t>(red[2] * 0.35));
  EXPECT_GT(fig(0, 1)[0], fig(0, 1)[2]);      // low confidence -> blue
  EXPECT_EQ(fig(0, 2), cv::Vec3b(0, 0, 0));   // NaN confidence -> black
  EXPECT_EQ(fig(0, 7), red);                  // zero error -> red
  EXPECT_EQ(fig(0, 8), blue);                 // error >= max -> blue
  EXPECT_EQ(fig(1, 7), cv::Vec3b(0, 0, 0));   // no ground truth -> black
  EXPECT_EQ(fig(1, 9), cv::Vec3b(0, 0, 0));   // no shift -> black
  EXPECT_EQ(fig(0, 14), red);                 // colour bar top
  EXPECT_THROW(render_confidence_figure(shifts, FloatImage(3, 3), err), Error);
}

}  // namespace
}  // namespace binfuse::stereo
