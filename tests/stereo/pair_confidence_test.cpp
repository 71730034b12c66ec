// stereo/pair_confidence: one pair's pipeline from its files. A random texture and its copy moved
// by 5 px (x_r = x_l - 5) with a disparity map of 5 px: the range is [5 - margin, 5 + margin], the
// cost curve of a pixel is the brute-force NCC cost of stereo_test_util.h at every shift, and its
// confidence is C = (NCC(s1) + 1) / 2 * exp(-c(s1) / 2 sigma^2) / sum_{M u {s1}} exp(-c / 2 sigma^2)
// over the local minima M of those brute-force costs; the evaluation, the probability and the
// figure come only when asked for.
#include "binfuse/stereo/pair_confidence.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/image_files.h"
#include "binfuse/stereo/inlier_model.h"
#include "stereo_test_util.h"
#include "test_support.h"

namespace binfuse::stereo {
namespace {

constexpr int kShift = 5, kWidth = 48, kHeight = 20;

struct PairFiles {
  test::TempDir dir;
  GrayImage left, right;
  PairConfidenceRequest request;
  PairFiles() {
    left = test::random_image(kWidth, kHeight, 7);
    right = GrayImage(kHeight, kWidth);
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) right(y, x) = left(y, std::min(x + kShift, kWidth - 1));
    io::write_gray_image(dir / "left.png", left);
    io::write_gray_image(dir / "right.png", right);
    io::write_float_tiff(dir / "disparity.tiff", FloatImage(kHeight, kWidth, float(kShift)));
    request.left = dir / "left.png";
    request.right = dir / "right.png";
    request.files.disparity = dir / "disparity.tiff";
  }
};

TEST(PairConfidence, CostCurveAndConfidenceMatchTheBruteForceCosts) {
  PairFiles f;
  const int x = 20, y = 9;
  f.request.cost_curve_pixel = cv::Point(x, y);
  const PairConfidence r = pair_confidence(f.request);
  const int margin = f.request.config.shift_margin_px;
  EXPECT_EQ(r.shifts.range.min_shift, kShift - margin);
  EXPECT_EQ(r.shifts.range.max_shift, kShift + margin);
  EXPECT_TRUE(r.shifts.truth.empty());
  ASSERT_TRUE(r.cost_curve.has_value());
  const auto& curve = r.cost_curve->curve;
  ASSERT_EQ(curve.size(), size_t(2 * margin + 1));
  std::vector<double> cost;
  for (int s = kShift - margin; s <= kShift + margin; ++s) cost.push_back(test::brute_force_cost(f.left, f.right, x, y, s, 3));
  for (size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(curve[i].shift, kShift - margin + int(i));
    EXPECT_NEAR(curve[i].cost, cost[i], 1e-4) << curve[i].shift;
  }
  EXPECT_EQ(r.cost_curve->s1, kShift);
  // C by hand from the brute-force costs.
  const double sigma = f.request.config.mlm_sigma;
  const size_t i1 = size_t(margin);
  double denominator = 1.0;  // s1's own term, relative to exp(-c(s1) / 2 sigma^2)
  for (size_t i = 1; i + 1 < cost.size(); ++i)
    if (i != i1 && cost[i] < cost[i - 1] && cost[i] <= cost[i + 1])
      denominator += std::exp(-(cost[i] - cost[i1]) / (2 * sigma * sigma));
  const double expected = (1.0 - cost[i1] + 1.0) / 2.0 / denominator;
  ASSERT_TRUE(r.cost_curve->confidence.has_value());
  EXPECT_NEAR(r.cost_curve->confidence->confidence, expected, 1e-4);
  EXPECT_NEAR(r.maps.confidence(y, x), expected, 1e-4);
  EXPECT_GT(expected, 0.5);  // the true shift of a random texture
  EXPECT_EQ(r.maps.pixels_with_shift, long(kWidth * kHeight));
  // Nothing else was asked for.
  EXPECT_TRUE(r.probability.empty());
  EXPECT_FALSE(r.evaluation.has_value());
  EXPECT_TRUE(r.figure.empty());
  EXPECT_TRUE(r.maps.left_right.empty());
}

TEST(PairConfidence, ProbabilityEvaluationAndFigureWhenAskedFor) {
  PairFiles f;
  f.request.files.gt_disparity = f.dir / "disparity.tiff";  // the raw shifts are the true ones
  f.request.model = "builtin";
  f.request.evaluate = true;
  f.request.figure = true;
  const PairConfidence r = pair_confidence(f.request);
  ASSERT_FALSE(r.shifts.truth.empty());
  EXPECT_FLOAT_EQ(r.shifts.truth(3, 4), float(kShift));
  ASSERT_EQ(r.probability.size(), r.maps.confidence.size());
  const FloatImage expected = InlierModel::builtin_default().probability_map(r.maps.confidence);
  EXPECT_FLOAT_EQ(r.probability(9, 20), expected(9, 20));
  ASSERT_TRUE(r.evaluation.has_value());
  EXPECT_GT(r.evaluation->pixels, 0);  // where C, NCC and the left-right baseline are all finite
  EXPECT_LE(r.evaluation->pixels, long(kWidth * kHeight));
  EXPECT_DOUBLE_EQ(r.evaluation->error_rate, 0.0);  // every assigned shift is the true one
  EXPECT_FALSE(r.maps.left_right.empty());          // the evaluation's baseline
  EXPECT_FALSE(r.figure.empty());
  EXPECT_FALSE(r.cost_curve.has_value());
}

TEST(PairConfidence, ErrorsNameTheFileOrTheField) {
  PairFiles f;
  f.request.evaluate = true;  // without ground truth
  try {
    pair_confidence(f.request);
    ADD_FAILURE() << "an evaluation without ground truth was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "files.gt_depth / files.gt_disparity");
  }
  f.request.evaluate = false;
  f.request.left = f.dir / "missing.png";
  try {
    pair_confidence(f.request);
    ADD_FAILURE() << "a missing image was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.where().find("missing.png"), std::string::npos) << e.what();
  }
  f.request.left = f.dir / "left.png";
  f.request.model = (f.dir / "no_model.json").string();
  EXPECT_THROW(pair_confidence(f.request), Error);
}

}  // namespace
}  // namespace binfuse::stereo
