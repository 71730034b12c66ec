// Entropy, match model and cell walk of the view planner, against independent truth: numeric
// integration, hand-computed angles, brute-force sampling.
#include "binfuse/nbv/entropy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "binfuse/core/error.h"
#include "binfuse/nbv/cell_walk.h"
#include "binfuse/nbv/match_model.h"

namespace binfuse::nbv {
namespace {

// -integral of f ln f over (0, 1) for the Beta(a, b) density, by the midpoint rule on a grid fine
// enough for the parameters used here (a, b >= 1 keeps the density bounded).
double beta_entropy_numeric(double a, double b) {
  const double log_norm = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b);
  const int n = 200000;
  double h = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    const double log_f = log_norm + (a - 1) * std::log(x) + (b - 1) * std::log1p(-x);
    h -= std::exp(log_f) * log_f / n;
  }
  return h;
}

TEST(Entropy, DigammaMatchesKnownValues) {
  EXPECT_NEAR(digamma(1.0), -0.5772156649015329, 1e-12);
  EXPECT_NEAR(digamma(0.5), -1.9635100260214235, 1e-12);
  EXPECT_NEAR(digamma(10.0), 2.251752589066721, 1e-12);
  EXPECT_NEAR(digamma(0.1), -10.423754940411076, 1e-10);
}

TEST(Entropy, BetaEntropyMatchesNumericIntegration) {
  EXPECT_NEAR(beta_entropy(1.0, 1.0), 0.0, 1e-12);
  for (auto [a, b] : {std::pair{2.0, 2.0}, {9.0, 1.0}, {3.5, 7.25}, {20.0, 4.0}})
    EXPECT_NEAR(beta_entropy(a, b), beta_entropy_numeric(a, b), 1e-5) << a << " " << b;
}

TEST(Entropy, InformationGainsFollowTheirDefinitions) {
  // Beta: H(a, b) - [pi H(a+1, b) + (1-pi) H(a, b+1)], in bits, from the numeric entropies.
  const double a = 4.0, b = 2.0, pi = 0.8;
  const double expected = (beta_entropy_numeric(a, b) - pi * beta_entropy_numeric(a + 1, b) -
                           (1 - pi) * beta_entropy_numeric(a, b + 1)) / std::log(2.0);
  EXPECT_NEAR(beta_information_gain(a, b, pi), expected, 1e-5);
  EXPECT_GT(beta_information_gain(a, b, pi), 0.0);
  // At the Beta's own predictive probability the gain is a mutual information: never negative,
  // even where another pi gives a negative one (a voxel sure of inliers, told to expect outliers).
  EXPECT_LT(beta_information_gain(30.0, 1.0, 0.5), 0.0);
  for (auto [aa, bb] : {std::pair{30.0, 1.0}, {1.0, 30.0}, {0.3, 0.2}, {5.0, 5.0}, {900.0, 40.0}})
    EXPECT_GE(beta_information_gain(aa, bb, aa / (aa + bb)), 0.0) << aa << " " << bb;
  // More evidence, less to learn.
  EXPECT_LT(beta_information_gain(40.0, 20.0, pi), beta_information_gain(4.0, 2.0, pi));
  // Gaussian: a variance of 3 observed with variance 1 falls to 3/4: 0.5 log2(4) = 1 bit.
  EXPECT_DOUBLE_EQ(gaussian_information_gain(3.0, 1.0), 1.0);
}

TEST(Entropy, TabulatedBetaGainIsWithinOnePercentOfTheExactOne) {
  const BetaGainTable table;
  double worst = 0.0;
  for (double s : {0.2, 0.9, 3.0, 10.0, 17.3, 55.0, 300.0, 2000.0})
    for (double m : {0.02, 0.1, 0.33, 0.5, 0.71, 0.9, 0.97}) {
      const double exact = beta_information_gain(m * s, (1 - m) * s, m);
      if (exact < 1e-4) continue;
      const double got = table(static_cast<float>(m * s), static_cast<float>((1 - m) * s));
      worst = std::max(worst, std::abs(got - exact) / exact);
    }
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(table(0.0f, 0.0f), 0.0);
}

TEST(MatchModel, AnglesOfAFrontalAndAnObliqueViewOfAPlane) {
  const Eigen::Vector3d p(0, 0, 0), n(0, 0, -1);  // the orientation does not matter
  // Sensor straight above: the projector's ray comes back into the cameras.
  MatchGeometry g = match_geometry(p, n, {0, 0, 100}, {0, 0, 100}, {0, 0, 100});
  EXPECT_NEAR(g.incidence_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.specular_deg, 0.0, 1e-6);
  // Left camera at 45 degrees, projector and right camera straight above: the mirrored projector
  // ray goes straight up, 45 degrees from the left camera, 0 from the right one (the nearer).
  g = match_geometry(p, n, {100, 0, 100}, {0, 0, 100}, {0, 0, 100});
  EXPECT_NEAR(g.incidence_deg, 45.0, 1e-9);
  EXPECT_NEAR(g.specular_deg, 0.0, 1e-6);
  // Everything at 45 degrees on one side: the mirror ray leaves on the other side, 90 degrees off.
  g = match_geometry(p, n, {100, 0, 100}, {100, 0, 100}, {100, 0, 100});
  EXPECT_NEAR(g.specular_deg, 90.0, 1e-6);
}

TEST(MatchModel, ProbabilityIsTheSmoothedRateOfItsBin) {
  MatchModel m;  // 10 degree bins, smoothing 4
  for (int i = 0; i < 6; ++i) m.add({5.0, 5.0}, i < 1);     // bin (0, 0): 1 of 6
  for (int i = 0; i < 14; ++i) m.add({35.0, 95.0}, i < 13);  // bin (3, 9): 13 of 14
  const double p0 = 14.0 / 20.0;
  EXPECT_DOUBLE_EQ(m.overall_rate(), p0);
  EXPECT_NEAR(m.probability({2.0, 9.9}), (1 + 4 * p0) / (6 + 4), 1e-12);
  EXPECT_NEAR(m.probability({39.0, 91.0}), (13 + 4 * p0) / (14 + 4), 1e-12);
  EXPECT_NEAR(m.probability({70.0, 20.0}), p0, 1e-12);  // an empty bin
  EXPECT_EQ(m.samples(), 20u);
  EXPECT_DOUBLE_EQ(MatchModel().probability({10, 10}), 1.0);  // nothing learned: no penalty
}

TEST(MatchModel, JsonRoundTripAndCorruptFilesAreRefused) {
  MatchModel m;
  m.add({12, 40}, true);
  m.add({12, 40}, false);
  m.trained_on = "test";
  const MatchModel back = MatchModel::from_json(m.to_json(), "test");
  EXPECT_EQ(back.good(), m.good());
  EXPECT_EQ(back.total(), m.total());
  EXPECT_EQ(back.trained_on, "test");
  nlohmann::json bad = m.to_json();
  bad["good"][0] = 5;  // more good than total
  EXPECT_THROW(MatchModel::from_json(bad, "bad.json"), Error);
  bad = m.to_json();
  bad["total"].erase(0);
  EXPECT_THROW(MatchModel::from_json(bad, "bad.json"), Error);
  EXPECT_THROW(MatchModel::from_json(nlohmann::json{{"kind", "other"}}, "bad.json"), Error);
  EXPECT_THROW(MatchModel(MatchModelConfig{0.0, 4.0, 1.0}), Error);
}

TEST(MatchModel, TheBuiltInModelIsTrainedAndPrefersFrontalViews) {
  const MatchModel& m = MatchModel::built_in();
  EXPECT_GT(m.samples(), 100000u);
  EXPECT_NE(m.trained_on.find("Scene_1"), std::string::npos);
  // Measured on the train split: near-normal views of the parts match far more often than grazing ones.
  EXPECT_GT(m.probability({5, 5}), 0.8);
  EXPECT_LT(m.probability({75, 130}), 0.3);
}

TEST(CellWalk, VisitsExactlyTheCellsThatDenseSamplingFinds) {
  const double h = 4.0;
  for (auto [o, d] : {std::pair{Eigen::Vector3d(1.3, 2.2, 0.7), Eigen::Vector3d(13.1, 4.9, -7.3)},
                      {Eigen::Vector3d(10.0, 10.0, 10.0), Eigen::Vector3d(-20.0, 0.0, 3.0)},
                      {Eigen::Vector3d(0.5, 7.9, 3.3), Eigen::Vector3d(0.0, 0.0, 17.0)}}) {
    std::vector<Eigen::Vector3i> walked;
    double last_exit = 0.0;
    bool contiguous = true;
    walk_cells(o, d, 0.0, 1.0, h, [&](const Eigen::Vector3i& c, double t0, double t1) {
      contiguous = contiguous && std::abs(t0 - last_exit) < 1e-12 && t1 >= t0;
      last_exit = t1;
      walked.push_back(c);
      return true;
    });
    EXPECT_TRUE(contiguous);
    EXPECT_NEAR(last_exit, 1.0, 1e-12);
    std::set<std::tuple<int, int, int>> sampled, visited;
    for (int i = 0; i <= 200000; ++i) {
      const Eigen::Vector3d p = o + (i / 200000.0) * d;
      sampled.insert({int(std::floor(p.x() / h)), int(std::floor(p.y() / h)), int(std::floor(p.z() / h))});
    }
    for (const auto& c : walked) visited.insert({c.x(), c.y(), c.z()});
    EXPECT_EQ(visited.size(), walked.size());  // each cell once
    EXPECT_EQ(visited, sampled);
  }
  // Box clipping.
  double t0 = 0.0, t1 = 1e9;
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  ASSERT_TRUE(clip_to_box(box, {-10, 5, 5}, {1, 0, 0}, t0, t1));
  EXPECT_DOUBLE_EQ(t0, 10.0);
  EXPECT_DOUBLE_EQ(t1, 20.0);
  t0 = 0.0;
  t1 = 1e9;
  EXPECT_FALSE(clip_to_box(box, {-10, 15, 5}, {1, 0, 0}, t0, t1));
}

}  // namespace
}  // namespace binfuse::nbv
