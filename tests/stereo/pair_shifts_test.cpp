// stereo/pair_shifts: the assigned and true shifts of one pair from its depth or disparity files,
// against shifts computed by hand from s = f B / Z - (cx_r - cx_l) and s = sign x scale x value,
// and the shift range [min round(s) - margin, max round(s) + margin].
#include "binfuse/stereo/pair_shifts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/io/image_files.h"
#include "test_support.h"

namespace binfuse::stereo {
namespace {

// 8 x 4 pixels, f = 100 px, B = 50 mm, cx_r - cx_l = 2 px: Z = 500 mm -> s = 10 - 2 = 8 px,
// Z = 250 mm -> s = 20 - 2 = 18 px, Z = 400 mm -> 12.5 - 2 = 10.5 px.
StereoRig small_rig() {
  StereoRig rig;
  rig.left = Camera{100.0, 100.0, 4.0, 2.0, 8, 4, 1.0};
  rig.right = rig.left;
  rig.right.cx = 6.0;
  rig.baseline_mm = 50.0;
  return rig;
}

const GrayImage kImage(4, 8, uint8_t(100));

TEST(PairShifts, DepthThroughTheRigAndDisparityGroundTruth) {
  test::TempDir tmp;
  FloatImage depth(4, 8, 500.0f);
  depth(1, 2) = 250.0f;
  depth(3, 7) = 0.0f;    // no depth
  depth(2, 5) = 400.0f;
  io::write_float_tiff(tmp / "depth.tiff", depth);
  FloatImage disparity(4, 8, 16.0f);  // x 0.5 = 8 px
  disparity(0, 0) = 0.0f;             // no disparity
  disparity(1, 2) = 36.0f;            // 18 px
  io::write_float_tiff(tmp / "gt.tiff", disparity);

  PairShiftFiles f;
  f.depth = tmp / "depth.tiff";
  f.gt_disparity = tmp / "gt.tiff";
  f.rig = small_rig();
  f.disparity_scale = 0.5;
  const PairShifts s = read_pair_shifts(kImage, kImage, f, 3);
  EXPECT_FLOAT_EQ(s.assigned(0, 0), 8.0f);
  EXPECT_FLOAT_EQ(s.assigned(1, 2), 18.0f);
  EXPECT_FLOAT_EQ(s.assigned(2, 5), 10.5f);
  EXPECT_TRUE(std::isnan(s.assigned(3, 7)));
  EXPECT_EQ(s.range.min_shift, 8 - 3);   // round(8) - margin
  EXPECT_EQ(s.range.max_shift, 18 + 3);  // round(18) + margin
  ASSERT_FALSE(s.truth.empty());
  EXPECT_TRUE(std::isnan(s.truth(0, 0)));
  EXPECT_FLOAT_EQ(s.truth(0, 1), 8.0f);
  EXPECT_FLOAT_EQ(s.truth(1, 2), 18.0f);

  // A given range is kept as it is; a disparity map with sign -1: s = -scale x value.
  f = PairShiftFiles{};
  f.disparity = tmp / "gt.tiff";
  f.disparity_scale = 0.25;
  f.shift_sign = -1;
  f.range = ShiftRange{-12, 0};
  const PairShifts d = read_pair_shifts(kImage, kImage, f, 3);
  EXPECT_FLOAT_EQ(d.assigned(0, 1), -4.0f);
  EXPECT_FLOAT_EQ(d.assigned(1, 2), -9.0f);
  EXPECT_EQ(d.range.min_shift, -12);
  EXPECT_EQ(d.range.max_shift, 0);
  EXPECT_TRUE(d.truth.empty());  // no ground truth given
}

TEST(PairShifts, ErrorsNameTheFileOrTheField) {
  test::TempDir tmp;
  io::write_float_tiff(tmp / "small.tiff", FloatImage(2, 3, 5.0f));
  io::write_float_tiff(tmp / "empty.tiff", FloatImage(4, 8, 0.0f));
  PairShiftFiles f;
  f.disparity = tmp / "small.tiff";
  try {
    read_pair_shifts(kImage, kImage, f, 3);
    ADD_FAILURE() << "a 3x2 disparity map was accepted for 8x4 images";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (tmp / "small.tiff").string());
    EXPECT_EQ(e.problem(), "disparity map is 3x2 but the images are 8x4");
  }
  f.disparity = tmp / "empty.tiff";  // no valid pixel and no range given: nothing to search
  try {
    read_pair_shifts(kImage, kImage, f, 3);
    ADD_FAILURE() << "a disparity map without a valid pixel was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (tmp / "empty.tiff").string());
  }
  f.disparity.clear();
  f.gt_disparity = tmp / "small.tiff";
  f.range = ShiftRange{0, 15};
  f.depth = tmp / "empty.tiff";  // depth without the rig
  try {
    read_pair_shifts(kImage, kImage, f, 3);
    ADD_FAILURE() << "a depth map without a rig was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "rig");
  }
  f.depth.clear();
  f.range.reset();  // StereoSGBM without the range to search
  try {
    read_pair_shifts(kImage, kImage, f, 3);
    ADD_FAILURE() << "SGBM without a range was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "range");
  }
  f.depth = tmp / "empty.tiff";  // wrong-sized ground truth
  f.rig = small_rig();
  f.range = ShiftRange{0, 15};
  try {
    read_pair_shifts(kImage, kImage, f, 3);
    ADD_FAILURE() << "a 3x2 ground truth was accepted for 8x4 images";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (tmp / "small.tiff").string());
    EXPECT_EQ(e.problem(), "ground-truth disparity does not fit the images");
  }
}

}  // namespace
}  // namespace binfuse::stereo
