// The confidence's image files: a float TIFF keeps NaN and every value bit for bit, a 16-bit PNG
// depth is value x unit, a float TIFF depth is read as mm, and wrong kinds are refused.
#include "binfuse/io/image_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(ImageFiles, FloatTiffRoundTripKeepsNanAndValues) {
  test::TempDir dir;
  FloatImage image(2, 3, 0.0f);
  image(0, 0) = 1.25f;
  image(0, 1) = std::numeric_limits<float>::quiet_NaN();
  image(1, 2) = -3.0e-7f;
  write_float_tiff(dir / "m.tiff", image);
  const DepthImage back = read_depth_any(dir / "m.tiff", 1.0);
  ASSERT_EQ(back.rows, 2);
  ASSERT_EQ(back.cols, 3);
  EXPECT_EQ(back(0, 0), 1.25f);
  EXPECT_TRUE(std::isnan(back(0, 1)));
  EXPECT_EQ(back(1, 2), -3.0e-7f);
  EXPECT_EQ(back(1, 0), 0.0f);
  EXPECT_THROW(write_float_tiff(dir / "m.png", image), Error);
}

TEST(ImageFiles, PngDepthIsValueTimesUnitAndDisparityIsAsStored) {
  test::TempDir dir;
  cv::Mat_<uint16_t> raw(1, 2);
  raw(0, 0) = 0;
  raw(0, 1) = 16000;
  ASSERT_TRUE(cv::imwrite((dir / "d.png").string(), raw));
  const DepthImage depth = read_depth_any(dir / "d.png", 0.03125);
  EXPECT_EQ(depth(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(depth(0, 1), 500.0f);  // 16000 x 0.03125 mm
  const cv::Mat disparity = read_disparity(dir / "d.png");
  EXPECT_EQ(disparity.type(), CV_16UC1);
  EXPECT_EQ(disparity.at<uint16_t>(0, 1), 16000);
}

TEST(ImageFiles, WrongKindsAreRefused) {
  test::TempDir dir;
  const cv::Mat colour(2, 2, CV_8UC3, cv::Scalar(1, 2, 3));
  write_png(dir / "c.png", colour);
  EXPECT_EQ(cv::imread((dir / "c.png").string(), cv::IMREAD_UNCHANGED).channels(), 3);
  EXPECT_THROW(read_disparity(dir / "c.png"), Error);          // a colour picture
  EXPECT_THROW(write_png(dir / "c.tiff", colour), Error);      // not .png
  const cv::Mat_<uint8_t> grey(2, 2, uint8_t{7});
  ASSERT_TRUE(cv::imwrite((dir / "g.tiff").string(), grey));
  EXPECT_THROW(read_depth_any(dir / "g.tiff", 1.0), Error);    // 8-bit TIFF is no depth in mm
  EXPECT_THROW(read_depth_any(dir / "none.tiff", 1.0), Error);
}

}  // namespace
}  // namespace binfuse::io
