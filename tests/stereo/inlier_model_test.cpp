#include "binfuse/stereo/inlier_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::stereo {
namespace {

// probability_map uses a per-bin table: it must equal probability() pixel by pixel, also at bin
// edges, outside [0, 1] and for NaN.
TEST(InlierModel, ProbabilityMapEqualsPerPixelProbability) {
  const InlierModel m = InlierModel::builtin_default();
  std::vector<float> values = {0.0f, 1.0f, -0.5f, 2.0f, 1e-9f, 0.999999f, NAN, INFINITY, -INFINITY};
  for (int b = 0; b <= m.bins(); ++b) {
    const float edge = static_cast<float>(b) / static_cast<float>(m.bins());
    values.insert(values.end(), {edge, std::nextafter(edge, -1.0f), std::nextafter(edge, 2.0f)});
  }
  for (int i = 0; i < 1000; ++i) values.push_back(static_cast<float>(i) / 999.0f);
  FloatImage c(1, static_cast<int>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) c(0, static_cast<int>(i)) = values[i];
  const FloatImage pi = m.probability_map(c);
  for (size_t i = 0; i < values.size(); ++i) {
    const double expected = m.probability(values[i]);
    if (std::isnan(expected))
      EXPECT_TRUE(std::isnan(pi(0, static_cast<int>(i)))) << values[i];
    else
      EXPECT_EQ(pi(0, static_cast<int>(i)), static_cast<float>(expected)) << values[i];
  }
}

TEST(InlierModel, ReproducesBayesRuleOnHandBuiltHistograms) {
  InlierModelConfig config;
  config.bins = 4;
  config.smoothing_count = 1.0;
  InlierHistogram h(config);
  // Bin counts (inliers / outliers): [0,.25): 1/7, [.25,.5): 2/5, [.5,.75): 3/2, [.75,1]: 10/0.
  const int in[4] = {1, 2, 3, 10}, out[4] = {7, 5, 2, 0};
  for (int b = 0; b < 4; ++b) {
    for (int i = 0; i < in[b]; ++i) h.add(0.25f * static_cast<float>(b) + 0.1f, true);
    for (int i = 0; i < out[b]; ++i) h.add(0.25f * static_cast<float>(b) + 0.1f, false);
  }
  h.add(NAN, true);  // ignored
  EXPECT_EQ(h.total(), 30u);
  const InlierModel m = InlierModel::train(h, "hand-built");
  // Add-one: p(C|i) = (n_i + 1) / (16 + 4), p(C|o) = (n_o + 1) / (14 + 4), p(i) = 16 / 30.
  EXPECT_NEAR(m.prior_inlier(), 16.0 / 30.0, 1e-12);
  for (int b = 0; b < 4; ++b) {
    const double pci = (in[b] + 1.0) / 20.0, pco = (out[b] + 1.0) / 18.0, pi = 16.0 / 30.0;
    const double expected = pci * pi / (pci * pi + pco * (1.0 - pi));
    EXPECT_NEAR(m.probability(0.25 * b + 0.1), expected, 1e-12) << b;
  }
  EXPECT_NEAR(m.probability(1.0), m.probability(0.9), 0.0);  // C = 1 is in the last bin
  EXPECT_NEAR(m.probability(-3.0), m.probability(0.0), 0.0);  // clamped
  EXPECT_TRUE(std::isnan(m.probability(NAN)));
  EXPECT_GT(m.probability(0.9), m.probability(0.1));
}

TEST(InlierModel, AddViewLabelsByShiftError) {
  InlierModelConfig config;
  config.bins = 2;
  config.inlier_threshold_px = 1.0;
  InlierHistogram h(config);
  FloatImage conf(1, 4), err(1, 4);
  conf << 0.1f, 0.2f, 0.8f, 0.9f;
  err << 0.5f, -1.5f, 1.0f, NAN;  // 1.0 is an inlier (<=), NaN = no ground truth
  h.add_view(conf, err);
  EXPECT_EQ(h.inliers(), (std::vector<uint64_t>{1, 1}));
  EXPECT_EQ(h.outliers(), (std::vector<uint64_t>{1, 0}));
}

TEST(InlierModel, JsonRoundTripAndProvenance) {
  const InlierModel m = InlierModel::from_densities({0.1, 0.2, 0.7}, {0.6, 0.3, 0.1}, 0.8, 1.0,
                                                    "unit test; 3 bins");
  binfuse::test::TempDir dir;
  m.save(dir / "model.json");
  const InlierModel r = InlierModel::load(dir / "model.json");
  EXPECT_EQ(r.p_confidence_given_inlier(), m.p_confidence_given_inlier());
  EXPECT_EQ(r.p_confidence_given_outlier(), m.p_confidence_given_outlier());
  EXPECT_EQ(r.prior_inlier(), 0.8);
  EXPECT_EQ(r.trained_on(), "unit test; 3 bins");
  EXPECT_EQ(r.inlier_threshold_px(), 1.0);
  for (double c : {0.0, 0.2, 0.5, 0.99}) EXPECT_EQ(r.probability(c), m.probability(c));
  // 0.7 * 0.8 / (0.7 * 0.8 + 0.1 * 0.2) in the last bin.
  EXPECT_NEAR(r.probability(0.9), 0.56 / 0.58, 1e-12);
}

TEST(InlierModel, BadInputIsAClearError) {
  binfuse::test::TempDir dir;
  EXPECT_THROW(InlierModel::load(dir / "missing.json"), Error);
  {
    std::ofstream(dir / "bad.json") << "{ not json";
  }
  EXPECT_THROW(InlierModel::load(dir / "bad.json"), Error);
  {
    std::ofstream(dir / "other.json") << R"({"format": "binfuse.inlier_model", "bins": 2})";
  }
  EXPECT_THROW(InlierModel::load(dir / "other.json"), Error);
  EXPECT_THROW(InlierModel::from_densities({0.5, 0.6}, {0.5, 0.5}, 0.5, 1.0, ""), Error);
  InlierHistogram only_inliers;
  only_inliers.add(0.5f, true);
  EXPECT_THROW(InlierModel::train(only_inliers, "x"), Error);
  InlierModelConfig bad;
  bad.bins = 1;
  EXPECT_THROW(InlierHistogram{bad}, Error);
}

}  // namespace
}  // namespace binfuse::stereo
