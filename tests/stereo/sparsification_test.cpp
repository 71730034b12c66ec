#include "binfuse/stereo/sparsification.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::stereo {
namespace {

TEST(Sparsification, HandComputedCurve) {
  // 4 pixels, confidence order: right, wrong, right, wrong.
  const auto c = sparsification_curve({0.9f, 0.8f, 0.7f, 0.1f}, {0, 1, 0, 1}, 4);
  EXPECT_EQ(c.kept_fraction, (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
  EXPECT_NEAR(c.error_rate[0], 0.0, 1e-12);
  EXPECT_NEAR(c.error_rate[1], 0.5, 1e-12);
  EXPECT_NEAR(c.error_rate[2], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(c.error_rate[3], 0.5, 1e-12);
  EXPECT_NEAR(c.auc, (0.0 + 0.5 + 1.0 / 3.0 + 0.5) / 4.0, 1e-12);
}

TEST(Sparsification, TiesAreAveragedSoConstantConfidenceIsRandomOrdering) {
  std::vector<float> c(1000, 0.5f);
  std::vector<uint8_t> wrong(1000, 0);
  for (size_t i = 0; i < 1000; i += 4) wrong[i] = 1;  // 25 % wrong
  const auto curve = sparsification_curve(c, wrong, 20);
  for (double e : curve.error_rate) EXPECT_NEAR(e, 0.25, 1e-12);
  EXPECT_NEAR(curve.auc, 0.25, 1e-12);
}

TEST(Sparsification, OptimalAucApproachesTheClosedForm) {
  const int n = 20000;
  FloatImage conf(1, n), err(1, n);
  for (int i = 0; i < n; ++i) {
    conf(0, i) = static_cast<float>((i * 7919) % n) / n;  // unrelated to the error
    err(0, i) = i % 5 == 0 ? 3.0f : 0.2f;                 // 20 % wrong
  }
  SparsificationConfig config;
  config.steps = 1000;
  const auto r = evaluate_sparsification(conf, err, {}, config);
  EXPECT_EQ(r.pixels, n);
  EXPECT_NEAR(r.error_rate, 0.2, 1e-12);
  EXPECT_NEAR(r.optimal_auc_continuous, 0.2 + 0.8 * std::log(0.8), 1e-12);
  EXPECT_NEAR(r.optimal.auc, r.optimal_auc_continuous, 2e-3);
  EXPECT_NEAR(r.curve.auc, 0.2, 0.02);  // unrelated confidence ~ random ordering
}

TEST(Sparsification, MaskAndNanSelectPixels) {
  FloatImage conf(1, 4), err(1, 4);
  conf << 0.9f, NAN, 0.5f, 0.4f;
  err << 0.0f, 5.0f, NAN, 2.0f;
  cv::Mat_<uint8_t> mask(1, 4, uint8_t{1});
  const auto r = evaluate_sparsification(conf, err, mask, {});
  EXPECT_EQ(r.pixels, 2);
  EXPECT_NEAR(r.error_rate, 0.5, 1e-12);
  const auto common = common_valid_pixels({conf, err});
  EXPECT_EQ(cv::countNonZero(common), 2);
  EXPECT_THROW(evaluate_sparsification(FloatImage(1, 3), err, {}, {}), Error);
  EXPECT_THROW(evaluate_sparsification(FloatImage(1, 4, NAN), err, {}, {}), Error);  // no pixels
}

TEST(Sparsification, ConfidenceErrorRelation) {
  FloatImage conf(1, 6), err(1, 6);
  conf << 0.05f, 0.15f, 0.55f, 0.65f, 0.95f, 0.99f;
  err << 4.0f, 3.0f, 2.0f, 1.5f, 0.5f, 0.1f;  // error falls as confidence rises
  const auto r = confidence_error_relation(conf, err, {}, 10, 1.0);
  EXPECT_NEAR(r.spearman, -1.0, 1e-12);
  EXPECT_EQ(r.count[0], 1);
  EXPECT_EQ(r.count[9], 2);
  EXPECT_NEAR(r.mean_abs_error_px[9], 0.3, 1e-6);
  EXPECT_NEAR(r.error_rate[5], 1.0, 1e-12);
  EXPECT_NEAR(r.error_rate[9], 0.0, 1e-12);
}

}  // namespace
}  // namespace binfuse::stereo

namespace binfuse::stereo {
namespace {

TEST(Sparsification, EvaluateConfidenceMapsOnCommonPixelsAndMask) {
  ConfidenceMaps maps;
  maps.confidence = FloatImage(1, 4);
  maps.confidence << 0.9f, 0.1f, 0.5f, 0.7f;
  maps.mlm = maps.confidence.clone();
  maps.ncc = FloatImage(1, 4);
  maps.ncc << 0.1f, 0.9f, NAN, 0.5f;  // pixel 2 drops out for every measure
  FloatImage assigned(1, 4), truth(1, 4);
  assigned << 10.0f, 12.0f, 3.0f, 7.0f;
  truth << 10.2f, 5.0f, 3.0f, 7.5f;  // pixel 1 is wrong (7 px)
  const auto e = evaluate_confidence_maps(maps, assigned, truth, {});
  EXPECT_EQ(e.pixels, 3);
  EXPECT_NEAR(e.error_rate, 1.0 / 3.0, 1e-12);
  // Confidence ranks the wrong pixel last: kept 1/3 and 2/3 are right, all has 1/3 wrong.
  const auto& c = e.measure("confidence").sparsification.curve;
  ASSERT_EQ(c.error_rate.size(), 20u);
  EXPECT_NEAR(c.error_rate.back(), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(c.error_rate[9], 0.0, 1e-12);  // p = 0.5 keeps round(1.5) = 2 right pixels
  // NCC ranks it first: the curve starts at 1.
  EXPECT_NEAR(e.measure("ncc").sparsification.curve.error_rate[0], 1.0, 1e-12);
  EXPECT_LT(e.measure("confidence").sparsification.curve.auc,
            e.measure("ncc").sparsification.curve.auc);
  EXPECT_THROW(e.measure("left_right"), Error);  // not computed
  cv::Mat_<uint8_t> mask(1, 4, uint8_t{1});
  mask(0, 0) = 0;
  EXPECT_EQ(evaluate_confidence_maps(maps, assigned, truth, {}, mask).pixels, 2);
  EXPECT_THROW(evaluate_confidence_maps(maps, FloatImage(1, 3), truth, {}), Error);
}

}  // namespace
}  // namespace binfuse::stereo
