#include "binfuse/stereo/confidence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "stereo_test_util.h"

namespace binfuse::stereo {
namespace {

using binfuse::test::brute_force_cost;
using binfuse::test::random_image;

TEST(ConfidenceOfCurve, OneSharpMinimumGivesNearlyOne) {
  // One deep minimum at shift 13 (cost 0.02); the other wiggles are high-cost local minima.
  std::vector<float> c = {1.0f, 0.95f, 1.1f, 1.0f, 0.9f, 1.2f, 0.02f, 1.1f, 1.05f, 1.2f};
  const auto r = confidence_of_curve(c, 7, 13, 0.3);
  EXPECT_EQ(r.local_minima, (std::vector<int>{8, 11, 13, 15}));
  // 1 / (1 + e^-(0.93 k) + e^-(0.88 k) + e^-(1.03 k)), k = 1 / (2 * 0.3^2).
  const double k = 1.0 / 0.18;
  EXPECT_NEAR(r.mlm, 1.0 / (1.0 + std::exp(-0.93 * k) + std::exp(-0.88 * k) + std::exp(-1.03 * k)),
              1e-6);
  EXPECT_GT(r.mlm, 0.98);
  EXPECT_NEAR(r.confidence, 0.99 * r.mlm, 1e-7);
}

TEST(ConfidenceOfCurve, TwoEqualMinimaGiveHalfTheNccFactor) {
  const std::vector<float> c = {0.9f, 0.3f, 0.9f, 0.8f, 0.3f, 1.0f};
  const auto r = confidence_of_curve(c, 0, 1, 0.3);
  EXPECT_NEAR(r.mlm, 0.5, 1e-12);
  EXPECT_NEAR(r.confidence, 0.5 * (2.0 - 0.3) / 2.0, 1e-7);
}

TEST(ConfidenceOfCurve, HandComputedMlmValues) {
  const std::vector<float> c = {0.8f, 0.3f, 0.6f, 0.2f, 0.5f, 0.4f, 0.9f};
  // sigma 0.5 -> 1/(2 sigma^2) = 2; minima at indices 1, 3, 5 (costs 0.3, 0.2, 0.4).
  // s1 = 3 (a minimum): e^-0.4 / (e^-0.6 + e^-0.4 + e^-0.8) = 0.401759579, C = 0.9 * that.
  auto r = confidence_of_curve(c, 0, 3, 0.5);
  EXPECT_NEAR(r.mlm, 0.401759579, 1e-6);
  EXPECT_NEAR(r.confidence, 0.361583621, 1e-6);
  // s1 = 4 (not a minimum, cost 0.5): e^-1 / (e^-0.6 + e^-0.4 + e^-0.8 + e^-1), C = 0.75 * that.
  r = confidence_of_curve(c, 0, 4, 0.5);
  EXPECT_NEAR(r.mlm, 0.180657172, 1e-6);
  EXPECT_NEAR(r.confidence, 0.135492879, 1e-6);
}

TEST(ConfidenceOfCurve, RangeEndsAreNeverMinimaAndPlateausCountOnce) {
  // Ends (0.1 and 0.05) are not minima; s1 at the first end is still in the denominator.
  // sigma 0.3: e^-0.1k / (e^-0.3k + e^-0.1k), k = 1/0.18 -> 0.752336199.
  auto r = confidence_of_curve({0.1f, 0.5f, 0.3f, 0.6f, 0.05f}, 0, 0, 0.3);
  EXPECT_EQ(r.local_minima, std::vector<int>{2});
  EXPECT_NEAR(r.mlm, 0.752336199, 1e-6);
  EXPECT_NEAR(r.confidence, 0.714719389, 1e-6);
  r = confidence_of_curve({0.9f, 0.4f, 0.4f, 0.8f}, 0, 2, 0.3);
  EXPECT_EQ(r.local_minima, std::vector<int>{1});
  EXPECT_NEAR(r.mlm, 0.5, 1e-7);  // s1 = 2 is the plateau's second shift, not counted as M
}

// Streaming result vs the direct definition on brute-force cost curves, for sigmas on both sides
// of the switch between the fixed and the per-pixel exponent reference (sigma 0.08).
class StreamingVsDirect : public ::testing::TestWithParam<double> {};

TEST_P(StreamingVsDirect, OnRandomImages) {
  const int w = 37, h = 21;
  const GrayImage left = random_image(w, h, 21, 40, 200), right = random_image(w, h, 22, 40, 200);
  const ShiftRange range{-5, 9};
  FloatImage shifts(h, w);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-7.0f, 11.0f);  // some outside the range
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) shifts(y, x) = (x + y) % 7 == 0 ? NAN : u(rng);
  ConfidenceConfig config;
  config.window_size_px = 5;
  config.mlm_sigma = GetParam();
  const auto maps = compute_confidence(left, right, shifts, range, config);
  long outside = 0, with_shift = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (std::isnan(shifts(y, x))) {
        EXPECT_TRUE(std::isnan(maps.confidence(y, x)));
        continue;
      }
      ++with_shift;
      const int s1 = static_cast<int>(std::lround(shifts(y, x)));
      if (!range.contains(s1)) {
        ++outside;
        EXPECT_TRUE(std::isnan(maps.confidence(y, x)));
        continue;
      }
      std::vector<float> curve;
      for (int s = range.min_shift; s <= range.max_shift; ++s)
        curve.push_back(static_cast<float>(brute_force_cost(left, right, x, y, s, 2)));
      const auto expected = confidence_of_curve(curve, range.min_shift, s1, config.mlm_sigma);
      ASSERT_NEAR(maps.mlm(y, x), expected.mlm, 1e-4) << x << "," << y;
      ASSERT_NEAR(maps.confidence(y, x), expected.confidence, 1e-4) << x << "," << y;
      ASSERT_NEAR(maps.ncc(y, x), 1.0 - curve[static_cast<size_t>(s1 - range.min_shift)], 2e-6);
    }
  EXPECT_EQ(maps.pixels_with_shift, with_shift);
  EXPECT_EQ(maps.pixels_outside_range, outside);
  EXPECT_GT(outside, 0);
}

INSTANTIATE_TEST_SUITE_P(Sigmas, StreamingVsDirect, ::testing::Values(0.03, 0.07, 0.2, 1.0));

// The exact mode works in tiles of 64 columns; with the left-right baseline it keeps whole rows.
// Both must give the same bits (all window sums are exact integers).
TEST(Confidence, ColumnTilesGiveTheWholeRowResult) {
  const int w = 150, h = 30;
  const GrayImage left = random_image(w, h, 41, 30, 220), right = random_image(w, h, 42, 30, 220);
  FloatImage shifts(h, w);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-6.0f, 14.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) shifts(y, x) = (3 * x + y) % 11 == 0 ? NAN : u(rng);
  ConfidenceConfig tiles, rows;
  rows.left_right_baseline = true;
  const auto a = compute_confidence(left, right, shifts, {-8, 16}, tiles);
  const auto b = compute_confidence(left, right, shifts, {-8, 16}, rows);
  const size_t bytes = size_t{w} * h * sizeof(float);
  EXPECT_EQ(std::memcmp(a.confidence.data, b.confidence.data, bytes), 0);
  EXPECT_EQ(std::memcmp(a.mlm.data, b.mlm.data, bytes), 0);
  EXPECT_EQ(std::memcmp(a.ncc.data, b.ncc.data, bytes), 0);
}

// Tile ranges (tile_range_width_px > 0): each pixel's curve spans its tile's own shifts +- the
// margin, clipped to the given range; checked against the direct definition on brute-force
// curves over exactly that range, and identical for any thread count.
TEST(Confidence, TileRangesEqualBruteForceOverEachTilesRange) {
  const int w = 100, h = 20, tile = 32, margin = 2;
  const GrayImage left = random_image(w, h, 51, 40, 200), right = random_image(w, h, 52, 40, 200);
  const ShiftRange range{-6, 12};
  FloatImage shifts(h, w);
  std::mt19937 rng(13);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Tiles with narrow, wide and no shifts (column 64..95 of rows 8..15 has none).
      const float centre = static_cast<float>((x / tile + y / 8) % 3) * 4.0f - 2.0f;
      std::uniform_real_distribution<float> u(centre - 1.5f, centre + 1.5f + static_cast<float>(x % 5 == 0) * 9.0f);
      shifts(y, x) = (y / 8 == 1 && x / tile == 2) || (x + 2 * y) % 9 == 0 ? NAN : u(rng);
    }
  ConfidenceConfig config;
  config.window_size_px = 5;
  config.shift_margin_px = margin;
  config.tile_range_width_px = tile;
  ConfidenceMaps maps, two;
  {
    ThreadLimit limit(1);
    maps = compute_confidence(left, right, shifts, range, config);
  }
  {
    ThreadLimit limit(2);
    two = compute_confidence(left, right, shifts, range, config);
  }
  EXPECT_EQ(std::memcmp(maps.confidence.data, two.confidence.data, size_t{w} * h * sizeof(float)), 0);
  long checked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float s = shifts(y, x);
      const int s1 = std::isfinite(s) ? static_cast<int>(std::lround(s)) : 0;
      if (!std::isfinite(s) || !range.contains(s1)) {
        EXPECT_TRUE(std::isnan(maps.confidence(y, x)));
        continue;
      }
      int lo = 1000, hi = -1000;  // the tile's shifts within the range, found independently
      for (int yy = y / 8 * 8; yy < std::min(h, y / 8 * 8 + 8); ++yy)
        for (int xx = x / tile * tile; xx < std::min(w, x / tile * tile + tile); ++xx) {
          const float t = shifts(yy, xx);
          if (!std::isfinite(t) || !range.contains(static_cast<int>(std::lround(t)))) continue;
          lo = std::min(lo, static_cast<int>(std::lround(t)));
          hi = std::max(hi, static_cast<int>(std::lround(t)));
        }
      const int first = std::max(range.min_shift, lo - margin), last = std::min(range.max_shift, hi + margin);
      std::vector<float> curve;
      for (int sh = first; sh <= last; ++sh)
        curve.push_back(static_cast<float>(brute_force_cost(left, right, x, y, sh, 2)));
      const auto expected = confidence_of_curve(curve, first, s1, config.mlm_sigma);
      ASSERT_NEAR(maps.mlm(y, x), expected.mlm, 1e-4) << x << "," << y;
      ASSERT_NEAR(maps.confidence(y, x), expected.confidence, 1e-4) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

TEST(Confidence, IdenticalForAnyThreadCount) {
  const GrayImage left = random_image(120, 70, 31), right = random_image(120, 70, 32);
  FloatImage shifts(70, 120, 3.0f);
  ConfidenceConfig config;
  config.left_right_baseline = true;
  ConfidenceMaps one, two;
  {
    ThreadLimit limit(1);
    one = compute_confidence(left, right, shifts, {-8, 20}, config);
  }
  {
    ThreadLimit limit(2);
    two = compute_confidence(left, right, shifts, {-8, 20}, config);
  }
  EXPECT_EQ(std::memcmp(one.confidence.data, two.confidence.data, 120 * 70 * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(one.left_right.data, two.left_right.data, 120 * 70 * sizeof(float)), 0);
}

// A random-dot pair with a known shift: high confidence at the true shift, low at a wrong one,
// a flat region gives NCC factor 1/2 and (no minima) C_MLM 1; the left-right check is 0 at the
// true shift.
TEST(Confidence, KnownShiftPair) {
  const int w = 90, h = 40, true_shift = 6;
  GrayImage left = random_image(w, h, 41);
  left(cv::Rect(60, 10, 25, 20)).setTo(128);  // texture-less patch
  GrayImage right(h, w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) right(y, x) = left(y, std::min(w - 1, x + true_shift));
  ConfidenceConfig config;
  config.left_right_baseline = true;
  config.mlm_sigma = 0.15;  // sharp: random-texture side minima (cost ~0.8) count for little
  const auto good = compute_confidence(left, right, FloatImage(h, w, float(true_shift)),
                                       {0, 16}, config);
  const auto bad = compute_confidence(left, right, FloatImage(h, w, float(true_shift + 4)),
                                      {0, 16}, config);
  for (int y = 5; y < 35; ++y)
    for (int x = 10; x < 50; ++x) {
      EXPECT_GT(good.confidence(y, x), 0.95f);
      EXPECT_LT(bad.confidence(y, x), 0.3f);
      EXPECT_EQ(good.left_right(y, x), 0.0f);
      EXPECT_LE(bad.left_right(y, x), -1.0f);
    }
  for (int y = 14; y < 26; ++y)
    for (int x = 67; x < 78; ++x) EXPECT_NEAR(good.confidence(y, x), 0.5f, 1e-6f);
}

// Left-right baseline against a brute-force winner-take-all over the full cost volume.
TEST(Confidence, LeftRightBaselineEqualsBruteForce) {
  const int w = 41, h = 13;
  const GrayImage left = random_image(w, h, 51), right = random_image(w, h, 52);
  const ShiftRange range{-4, 7};
  FloatImage shifts(h, w);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> u(-4, 7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) shifts(y, x) = static_cast<float>(u(rng));
  ConfidenceConfig config;
  config.window_size_px = 5;
  config.left_right_baseline = true;
  const auto maps = compute_confidence(left, right, shifts, range, config);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int s1 = static_cast<int>(shifts(y, x)), xr = x - s1;
      if (xr < 0 || xr >= w) {
        EXPECT_TRUE(std::isnan(maps.left_right(y, x)));
        continue;
      }
      // Right pixel xr: the shift s minimising the cost of left pixel xr + s (inside the image);
      // the smallest such shift on ties.
      int best_s = 0;
      double best = 1e9;
      for (int s = range.min_shift; s <= range.max_shift; ++s) {
        if (xr + s < 0 || xr + s >= w) continue;
        const double c = brute_force_cost(left, right, xr + s, y, s, 2);
        if (c < best - 1e-6) {
          best = c;
          best_s = s;
        }
      }
      EXPECT_EQ(maps.left_right(y, x), -static_cast<float>(std::abs(s1 - best_s))) << x << "," << y;
    }
}

TEST(Confidence, ShiftsFromDepthFollowTheRigFormula) {
  StereoRig rig = StereoRig::ensenso_default().scaled(0.125);
  DepthImage depth(rig.left.height, rig.left.width, 0.0f);
  depth(3, 4) = 450.0f;
  depth(5, 6) = NAN;
  const FloatImage s = shifts_from_depth(depth, rig);
  const double expected = rig.left.fx * rig.baseline_mm / 450.0 - (rig.right.cx - rig.left.cx);
  EXPECT_NEAR(s(3, 4), expected, 1e-4);
  EXPECT_LT(s(3, 4), 0.0f);  // the Ensenso's principal points make shifts negative
  EXPECT_TRUE(std::isnan(s(0, 0)) && std::isnan(s(5, 6)));
  const ShiftRange r = shift_range_of(s, 16);
  EXPECT_EQ(r.min_shift, static_cast<int>(std::lround(expected)) - 16);
  EXPECT_EQ(r.max_shift, static_cast<int>(std::lround(expected)) + 16);
  EXPECT_TRUE(shift_range_of(FloatImage(4, 4, NAN), 16).empty());
  EXPECT_THROW(shifts_from_depth(DepthImage(10, 10, 400.0f), rig), Error);  // size mismatch
}

TEST(Confidence, ShiftsFromDisparity) {
  cv::Mat_<uint16_t> d(2, 3, uint16_t{0});
  d(0, 1) = 100;
  const FloatImage s = shifts_from_disparity(d, 0.25, 1);
  EXPECT_FLOAT_EQ(s(0, 1), 25.0f);
  EXPECT_TRUE(std::isnan(s(0, 0)));
  EXPECT_FLOAT_EQ(shifts_from_disparity(d, 0.25, -1)(0, 1), -25.0f);
  EXPECT_THROW(shifts_from_disparity(d, 0.25, 0), Error);
  EXPECT_THROW(shifts_from_disparity(d, -1.0, 1), Error);
  EXPECT_THROW(shifts_from_disparity(cv::Mat(2, 2, CV_8UC3), 1.0, 1), Error);
}

TEST(Confidence, BadInputIsAClearError) {
  const GrayImage a = random_image(30, 20, 1);
  ConfidenceConfig config;
  EXPECT_THROW(compute_confidence(a, random_image(31, 20, 2), FloatImage(20, 30, 1.0f), {0, 4}, config), Error);
  EXPECT_THROW(compute_confidence(a, a, FloatImage(20, 31, 1.0f), {0, 4}, config), Error);  // disparity does not fit
  EXPECT_THROW(compute_confidence(a, a, FloatImage(20, 30, 1.0f), {5, 4}, config), Error);  // empty range
  config.window_size_px = 31;
  EXPECT_THROW(compute_confidence(a, a, FloatImage(20, 30, 1.0f), {0, 4}, config), Error);  // window > image
  config.window_size_px = 7;
  config.mlm_sigma = 0.0;
  EXPECT_THROW(compute_confidence(a, a, FloatImage(20, 30, 1.0f), {0, 4}, config), Error);
}

// F9 (docs/reliability.md): the fix texts quote the real defaults, not a number written beside them.
TEST(Confidence, ValidationFixTextsQuoteTheDefaults) {
  const ConfidenceConfig defaults;
  auto fix_of = [](const ConfidenceConfig& c) {
    try {
      validate(c);
    } catch (const Error& e) {
      return e.fix();
    }
    return std::string("(no error)");
  };
  ConfidenceConfig c;
  c.mlm_sigma = 0.0;
  std::ostringstream sigma;
  sigma << "e.g. " << defaults.mlm_sigma << " (the default)";
  EXPECT_NE(fix_of(c).find(sigma.str()), std::string::npos) << fix_of(c);
  c = ConfidenceConfig{};
  c.shift_margin_px = -5;
  EXPECT_NE(fix_of(c).find("e.g. " + std::to_string(defaults.shift_margin_px) + " (the default)"), std::string::npos)
      << fix_of(c);
  c = ConfidenceConfig{};
  c.window_size_px = 6;
  try {
    compute_confidence(random_image(30, 20, 1), random_image(30, 20, 1), FloatImage(20, 30, 1.0f), {0, 4}, c);
    ADD_FAILURE() << "window 6 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.fix().find("such as " + std::to_string(defaults.window_size_px) + " (the default)"), std::string::npos)
        << e.fix();
  }
}

}  // namespace
}  // namespace binfuse::stereo
