#include "binfuse/stereo/ncc_cost.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "stereo_test_util.h"

namespace binfuse::stereo {
namespace {

using binfuse::test::brute_force_cost;
using binfuse::test::random_image;

TEST(NccCost, EqualsBruteForceOnRandomImagesAllShiftsAndBorders) {
  for (int window : {3, 5, 7}) {
    GrayImage left = random_image(23, 17, 1u + static_cast<unsigned>(window));
    GrayImage right = random_image(23, 17, 100u + static_cast<unsigned>(window));
    // A constant patch exercises the zero-variance rule (cost 1).
    left(cv::Rect(2, 2, 9, 9)).setTo(77);
    right(cv::Rect(12, 5, 9, 9)).setTo(13);
    const ShiftRange range{-9, 12};  // negative shifts and windows wholly outside the right image
    const auto volume = ncc_cost_volume(left, right, range, {window});
    ASSERT_EQ(static_cast<int>(volume.size()), range.count());
    for (int s = range.min_shift; s <= range.max_shift; ++s)
      for (int y = 0; y < left.rows; ++y)
        for (int x = 0; x < left.cols; ++x) {
          const double expected = brute_force_cost(left, right, x, y, s, window / 2);
          ASSERT_NEAR(volume[static_cast<size_t>(s - range.min_shift)](y, x), expected, 2e-6)
              << "window " << window << " shift " << s << " pixel " << x << "," << y;
        }
  }
}

TEST(NccCost, ConstantWindowsCostOneAndPerfectMatchCostsZero) {
  GrayImage left = random_image(40, 20, 7);
  GrayImage right(left.size());
  // right(x - 4) = left(x): the true shift is 4 everywhere it is defined.
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 40; ++x) right(y, x) = left(y, std::min(39, x + 4));
  const auto volume = ncc_cost_volume(left, right, {0, 8}, {5});
  for (int y = 0; y < 20; ++y)
    for (int x = 6; x < 34; ++x) EXPECT_NEAR(volume[4](y, x), 0.0f, 1e-6f);
  GrayImage flat(20, 40, uint8_t{9});
  const auto flat_volume = ncc_cost_volume(left, flat, {0, 3}, {5});
  for (const auto& c : flat_volume)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 40; ++x) EXPECT_EQ(c(y, x), 1.0f);
}

TEST(NccCost, BlockSplitDoesNotChangeResults) {
  const GrayImage left = random_image(31, 29, 3), right = random_image(31, 29, 4);
  const NccCost cost(left, right, {-3, 5}, {7});
  NccCost::Workspace ws;
  for (int s = -3; s <= 5; ++s) {
    FloatImage whole(29, 31), parts(29, 31);
    cost.block_costs(0, 29, s, ws, whole[0]);
    for (int y0 = 0; y0 < 29; y0 += 4) cost.block_costs(y0, std::min(29, y0 + 4), s, ws, parts[y0]);
    EXPECT_EQ(cv::norm(whole, parts, cv::NORM_INF), 0.0);
    for (int y = 0; y < 29; y += 7)
      for (int x = 0; x < 31; x += 5) EXPECT_FLOAT_EQ(cost.cost_at(x, y, s), whole(y, x));
  }
}

TEST(NccCost, CostCurveMatchesBruteForce) {
  const GrayImage left = random_image(30, 12, 11), right = random_image(30, 12, 12);
  const auto curve = cost_curve(left, right, 0, 11, {-4, 6}, {5});
  ASSERT_EQ(curve.size(), 11u);
  for (const auto& p : curve)
    EXPECT_NEAR(p.cost, brute_force_cost(left, right, 0, 11, p.shift, 2), 2e-6);
  EXPECT_THROW(cost_curve(left, right, 30, 0, {0, 1}, {5}), Error);
}

TEST(NccCost, BadInputIsAClearError) {
  const GrayImage a = random_image(20, 10, 1), b = random_image(21, 10, 2);
  EXPECT_THROW(NccCost(a, b, {0, 4}, {5}), Error);                    // sizes differ
  EXPECT_THROW(NccCost(a, a, {3, 2}, {5}), Error);                    // empty range
  EXPECT_THROW(NccCost(a, a, {0, 4}, {11}), Error);                   // window > image height
  EXPECT_THROW(NccCost(a, a, {0, 4}, {4}), Error);                    // even window
  EXPECT_THROW(NccCost(GrayImage(), GrayImage(), {0, 4}, {5}), Error);  // empty images
  try {
    NccCost(a, b, {0, 4}, {5});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("20x10"), std::string::npos) << e.what();
  }
  const NccCost ok(a, a, {0, 4}, {5});
  NccCost::Workspace ws;
  std::vector<float> out(200);
  EXPECT_THROW(ok.block_costs(0, 10, 5, ws, out.data()), Error);  // shift outside the range
}

}  // namespace
}  // namespace binfuse::stereo
