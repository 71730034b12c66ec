#include <gtest/gtest.h>

#include "binfuse/stereo/inlier_model.h"

namespace binfuse::stereo {
namespace {

TEST(DefaultInlierModel, ParsesAndIsASensibleMapping) {
  const InlierModel m = InlierModel::builtin_default();
  EXPECT_EQ(m.bins(), 32);
  EXPECT_EQ(m.inlier_threshold_px(), 1.0);
  EXPECT_GT(m.prior_inlier(), 0.5);
  EXPECT_LT(m.prior_inlier(), 1.0);
  EXPECT_NE(m.trained_on().find("binfuse simulate"), std::string::npos);
  // Trained on data where confidence predicts correctness: low C -> well below the prior,
  // high C -> well above it.
  EXPECT_LT(m.probability(0.01), m.prior_inlier() - 0.3);
  EXPECT_GT(m.probability(0.99), 0.99);
  // Bayes' rule from its own densities.
  const double pi = m.prior_inlier();
  const double a = m.p_confidence_given_inlier()[31], o = m.p_confidence_given_outlier()[31];
  EXPECT_NEAR(m.probability(0.995), a * pi / (a * pi + o * (1 - pi)), 1e-12);
  // Round trip through JSON keeps it.
  const InlierModel r = InlierModel::from_json(m.to_json(), "round trip");
  EXPECT_EQ(r.probability(0.42), m.probability(0.42));
}

}  // namespace
}  // namespace binfuse::stereo
