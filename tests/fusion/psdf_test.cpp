#include "binfuse/fusion/psdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "binfuse/core/error.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {
namespace {

PsdfConfig config_with_truncation(double t) {
  PsdfConfig c;
  c.truncation_mm = t;
  return c;
}

TEST(Psdf, FirstObservationInitialisesThePosterior) {
  PsdfVoxel v;
  psdf_update(v, 0.7, 0.3, 0.9, config_with_truncation(1.5));
  EXPECT_FLOAT_EQ(v.mu, 0.7f);
  EXPECT_FLOAT_EQ(v.sigma2, 0.09f);
  EXPECT_FLOAT_EQ(v.a, 9.0f);  // kappa pi
  EXPECT_FLOAT_EQ(v.b, 1.0f);  // kappa (1 - pi)
  EXPECT_EQ(v.count, 1u);
}

TEST(Psdf, SecondObservationMatchesHandComputedValues) {
  // Values computed by hand (SPEC §7, step by step in double precision) for
  // mu = 0.2, sigma^2 = 0.25, a = b = 5, F = 0.5, tau = 0.4, pi = 0.8, t = 1.5.
  PsdfVoxel v{0.2f, 0.25f, 5.0f, 5.0f, 1};
  psdf_update(v, 0.5, 0.4, 0.8, config_with_truncation(1.5));
  EXPECT_NEAR(v.mu, 0.3591681044096686, 1e-6);
  EXPECT_NEAR(v.sigma2, 0.12114154419088086, 1e-6);
  EXPECT_NEAR(v.a, 5.616238165737615, 1e-5);
  EXPECT_NEAR(v.b, 4.90801528307793, 1e-5);
  EXPECT_EQ(v.count, 2u);
}

// The textbook Beta moment match of SPEC §7 in double (f, e, then a' = (e - f) / (f - e / f)),
// the independent reference for the closed form psdf_update evaluates in float.
std::pair<double, double> textbook_beta(double a, double b, double C1, double C2) {
  const double f = (C1 * (a + 1.0) + C2 * a) / (a + b + 1.0);
  const double e = (C1 * (a + 1.0) * (a + 2.0) + C2 * a * (a + 1.0)) / ((a + b + 1.0) * (a + b + 2.0));
  const double a_new = (e - f) / (f - e / f);
  return {a_new, a_new * (1.0 - f) / f};
}

TEST(Psdf, ClosedFormBetaMatchEqualsTheTextbookFormulaOverRandomStates) {
  // Random voxels and observations; C1 recomputed here in double from the same inputs.
  const PsdfConfig c = config_with_truncation(1.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ab(0.05, 200.0), mu(-1.4, 1.4), var(1e-4, 0.5), pi(0.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    PsdfVoxel v{static_cast<float>(mu(rng)), static_cast<float>(var(rng)), static_cast<float>(ab(rng)),
                static_cast<float>(ab(rng)), 3};
    const double F = mu(rng), tau = std::sqrt(var(rng)), p = std::clamp(pi(rng), 1e-4, 1.0 - 1e-4);
    const double s2 = v.sigma2, tau2 = tau * tau, d = F - v.mu;
    const double normal = std::exp(-0.5 * d * d / (s2 + tau2)) / std::sqrt(2.0 * M_PI * (s2 + tau2));
    const double c1 = p * normal, c2 = (1.0 - p) * 0.5 / 1.5;
    const auto [a_ref, b_ref] = textbook_beta(v.a, v.b, c1 / (c1 + c2), c2 / (c1 + c2));
    psdf_update(v, F, tau, p, c);
    worst = std::max({worst, std::abs(v.a - a_ref) / a_ref, std::abs(v.b - b_ref) / b_ref});
  }
  EXPECT_LT(worst, 2e-5);  // float rounding of the inputs and of C1, not the formula
}

TEST(Psdf, ExpOfNonPositiveArgumentsMatchesStdExp) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = -87.0f * static_cast<float>(i) / 200000.0f;
    const double e = std::exp(static_cast<double>(x));
    worst = std::max(worst, std::abs(exp_nonpositive(x) - e) / e);
  }
  EXPECT_LT(worst, 3e-7);
  EXPECT_FLOAT_EQ(exp_nonpositive(0.0f), 1.0f);
  EXPECT_GT(exp_nonpositive(-1000.0f), 0.0f);  // clamped at exp(-87), never 0 or NaN
  EXPECT_LT(exp_nonpositive(-1000.0f), 2e-38f);
}

TEST(Psdf, BatchUpdateIsBitIdenticalToOneUpdatePerVoxel) {
  // A block of 512 voxels (a quarter never observed) and 64 pixels whose sigma / pi include the
  // cases that give no observation (NaN or 0 sigma, NaN pi); each variant through both paths.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  FloatImage sigma(8, 8), pi(8, 8);
  for (int k = 0; k < 64; ++k) {
    sigma(k / 8, k % 8) = k % 11 == 0 ? std::nanf("") : (k % 13 == 0 ? 0.0f : 0.05f + 0.5f * u(rng));
    pi(k / 8, k % 8) = k % 7 == 0 ? std::nanf("") : u(rng);
  }
  std::vector<PsdfVoxel> start(512);
  for (auto& v : start)
    if (u(rng) > 0.25f) v = {2.0f * u(rng) - 1.0f, 0.01f + u(rng), 0.1f + 20.0f * u(rng), 0.1f + 20.0f * u(rng), 3};
  std::vector<uint32_t> local, pixel;
  std::vector<float> sdf;
  for (uint32_t i = 0; i < 512; i += 1 + static_cast<uint32_t>(u(rng) * 2.0f)) {
    local.push_back(i);
    pixel.push_back(static_cast<uint32_t>(u(rng) * 63.99f));
    sdf.push_back(3.0f * u(rng) - 1.5f);
  }
  for (const auto variant : {PsdfVariant::Ours, PsdfVariant::ConstantPi, PsdfVariant::ConstantTau}) {
    PsdfConfig c = config_with_truncation(1.5);
    c.variant = variant;
    const PsdfPolicy policy(c, sigma, pi);
    std::vector<PsdfVoxel> one = start, batch = start;
    for (size_t i = 0; i < local.size(); ++i) policy.update(one[local[i]], sdf[i], pixel[i]);
    policy.update_batch(batch.data(), local.data(), sdf.data(), pixel.data(), local.size());
    size_t changed = 0;
    for (size_t i = 0; i < 512; ++i) {
      ASSERT_EQ(std::memcmp(&one[i], &batch[i], sizeof(PsdfVoxel)), 0) << "voxel " << i;
      changed += std::memcmp(&one[i], &start[i], sizeof(PsdfVoxel)) != 0 ? 1u : 0u;
    }
    EXPECT_GT(changed, 150u);  // the updates did happen
  }
}

TEST(Psdf, GuardsKeepTheStateFinite) {
  const PsdfConfig c = config_with_truncation(1.5);
  // pi = 1 and an observation far from mu: the Gaussian underflows, the clamped outlier term keeps
  // C1 + C2 > 0 and the observation is treated as an outlier (mu barely moves).
  PsdfVoxel v{0.0f, 1e-6f, 50.0f, 1.0f, 10};
  psdf_update(v, 1.5, 1e-3, 1.0, c);
  EXPECT_TRUE(std::isfinite(v.mu) && std::isfinite(v.sigma2) && std::isfinite(v.a) && std::isfinite(v.b));
  EXPECT_NEAR(v.mu, 0.0f, 1e-3f);
  EXPECT_LT(v.a / (v.a + v.b), 50.0f / 51.0f);  // the inlier ratio drops
  // Variance floor: identical observations never collapse sigma below min_sigma_mm.
  PsdfVoxel w;
  for (int i = 0; i < 2000; ++i) psdf_update(w, 0.1, 1e-6, 0.9, c);
  EXPECT_GE(std::sqrt(w.sigma2), static_cast<float>(c.min_sigma_mm) * 0.999f);
  EXPECT_NEAR(w.mu, 0.1f, 1e-6f);
  EXPECT_TRUE(std::isfinite(w.a) && w.a > 0.0f && std::isfinite(w.b) && w.b > 0.0f);
}

TEST(Psdf, ConvergesToTheTruthUnderUniformOutliersWhereTsdfIsBiased) {
  // A voxel whose true signed distance is 0.3 mm; 70% of observations are inliers with 0.2 mm
  // noise, 30% are uniform on [-t, t] (t = 1.5 mm) but skewed: the outliers are drawn from
  // [0, t] so that the plain mean is pulled away from the truth.
  const double truth = 0.3, t = 1.5, noise = 0.2, inlier_ratio = 0.7;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, noise);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const PsdfConfig c = config_with_truncation(t);
  PsdfVoxel psdf;
  TsdfVoxel tsdf;
  const TsdfPolicy tsdf_policy;
  for (int i = 0; i < 400; ++i) {
    const bool inlier = unit(rng) < inlier_ratio;
    double F = inlier ? truth + gauss(rng) : t * unit(rng);
    F = std::min(F, t);
    psdf_update(psdf, F, noise, 0.6, c);
    tsdf_policy.update(tsdf, static_cast<float>(F), 0);
  }
  EXPECT_NEAR(psdf.mu, truth, 0.05);
  // The Beta posterior's mean approaches the inlier ratio.
  EXPECT_NEAR(psdf.a / (psdf.a + psdf.b), inlier_ratio, 0.1);
  // Plain averaging: 0.7 * 0.3 + 0.3 * 0.75 = 0.435.
  EXPECT_GT(std::abs(tsdf.sdf - truth), 0.1);
  EXPECT_LT(std::abs(psdf.mu - truth), std::abs(tsdf.sdf - truth) / 3.0);
}

TEST(Psdf, PolicyVariantsAndBadMaps) {
  FloatImage sigma(2, 2, 0.2f), pi(2, 2, 0.9f), small(1, 1, 0.5f);
  PsdfConfig c;
  EXPECT_THROW(PsdfPolicy(c, FloatImage(), pi), Error);
  EXPECT_THROW(PsdfPolicy(c, sigma, FloatImage()), Error);
  EXPECT_THROW(PsdfPolicy(c, sigma, small), Error);
  c.kappa = 0.0;
  EXPECT_THROW(PsdfPolicy(c, sigma, pi), Error);
  c.kappa = 10.0;
  // A pixel without a geometric sigma (0 or NaN) gives no observation.
  sigma(0, 1) = 0.0f;
  sigma(1, 0) = std::nanf("");
  const PsdfPolicy policy(c, sigma, pi);
  PsdfVoxel v;
  policy.update(v, 0.1f, 1);
  policy.update(v, 0.1f, 2);
  EXPECT_EQ(v.count, 0u);
  policy.update(v, 0.1f, 0);
  EXPECT_EQ(v.count, 1u);
  EXPECT_FLOAT_EQ(v.a, 9.0f);
  // Constant pi (plain Vogiatzis): no pi map needed, the first observation uses constant_pi.
  c.variant = PsdfVariant::ConstantPi;
  const PsdfPolicy vogiatzis(c, sigma, FloatImage());
  PsdfVoxel w;
  vogiatzis.update(w, 0.1f, 0);
  EXPECT_FLOAT_EQ(w.a, 5.0f);
  // Constant tau: no sigma map needed.
  c.variant = PsdfVariant::ConstantTau;
  c.constant_tau_mm = 0.7;
  const PsdfPolicy const_tau(c, FloatImage(), pi);
  PsdfVoxel x;
  const_tau.update(x, 0.1f, 1);
  EXPECT_NEAR(x.sigma2, 0.49f, 1e-6f);
  EXPECT_EQ(parse_psdf_variant("psdf-const-pi"), PsdfVariant::ConstantPi);
  EXPECT_THROW(parse_psdf_variant("psdf-magic"), Error);
}

TEST(Psdf, TauFloorRaisesSmallSigmasOnlyAndKeepsPixelsWithoutOne) {
  // Pixel 0: sigma 0.05 mm (below the floor), 1: 0.6 mm (above), 2: no sigma (0), 3: NaN.
  FloatImage sigma(2, 2, 0.0f), pi(2, 2, 0.8f);
  sigma(0, 0) = 0.05f;
  sigma(0, 1) = 0.6f;
  sigma(1, 1) = std::nanf("");
  PsdfConfig c;
  c.min_tau_mm = 0.3;
  const PsdfPolicy floored(c, sigma, pi);
  // First observation: sigma2 = tau^2 = max(sigma, 0.3)^2.
  PsdfVoxel v0, v1, v2, v3;
  floored.update(v0, 0.2f, 0);
  floored.update(v1, 0.2f, 1);
  floored.update(v2, 0.2f, 2);
  floored.update(v3, 0.2f, 3);
  EXPECT_NEAR(v0.sigma2, 0.09f, 1e-7f);
  EXPECT_NEAR(v1.sigma2, 0.36f, 1e-7f);
  EXPECT_EQ(v2.count, 0u);
  EXPECT_EQ(v3.count, 0u);
  // A second observation F = 0.5 at the floored pixel, by hand with tau = 0.3 mm: s^2 = 0.045,
  // m = 0.35; C1 = 0.8 N(0.5 | 0.2, 0.18) / (0.8 N + 0.2 / 3) = 0.897832 (t = 1.5 mm), so
  // mu' = C1 0.35 + (1 - C1) 0.2 = 0.334675.
  floored.update(v0, 0.5f, 0);
  EXPECT_NEAR(v0.mu, 0.334675f, 2e-6f);
  EXPECT_EQ(v0.count, 2u);
  // Without the floor the 0.05 mm pixel keeps its own tau.
  c.min_tau_mm = 0.0;
  PsdfVoxel unfloored;
  PsdfPolicy(c, sigma, pi).update(unfloored, 0.2f, 0);
  EXPECT_NEAR(unfloored.sigma2, 0.0025f, 1e-8f);
  // Constant tau has no sigma map: the floor does not apply to it (tau stays constant_tau_mm).
  c.variant = PsdfVariant::ConstantTau;
  c.constant_tau_mm = 0.1;
  c.min_tau_mm = 0.3;
  PsdfVoxel constant;
  PsdfPolicy(c, FloatImage(), pi).update(constant, 0.2f, 0);
  EXPECT_NEAR(constant.sigma2, 0.01f, 1e-8f);
  c.variant = PsdfVariant::Ours;
  c.min_tau_mm = -0.1;
  EXPECT_THROW(c.validate(), Error);
  c.min_tau_mm = std::nan("");
  EXPECT_THROW(PsdfPolicy(c, sigma, pi), Error);
}

TEST(Psdf, SurfaceGateNeedsConvergedVoxelsOnBothEnds) {
  const PsdfSurface gate{0.5f, 0.6f};
  const PsdfVoxel good{-0.1f, 0.04f, 8.0f, 2.0f, 5};
  const PsdfVoxel uncertain{0.1f, 1.0f, 8.0f, 2.0f, 5};   // sigma 1 mm
  const PsdfVoxel outlier{0.1f, 0.04f, 2.0f, 8.0f, 5};    // inlier ratio 0.2
  EXPECT_TRUE(gate.edge_gate(good, good));
  EXPECT_FALSE(gate.edge_gate(good, uncertain));
  EXPECT_FALSE(gate.edge_gate(outlier, good));
  float attributes[2];
  gate.attributes(good, attributes);
  EXPECT_FLOAT_EQ(attributes[0], 0.2f);
  EXPECT_FLOAT_EQ(attributes[1], 0.8f);
}

}  // namespace
}  // namespace binfuse::fusion
