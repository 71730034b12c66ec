// The point pair feature, alpha and quantisation against hand-computed values.
#include "binfuse/pose/ppf_feature.h"

#include <gtest/gtest.h>

#include <numbers>

namespace binfuse::pose {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
using V = Eigen::Vector3f;

TEST(PpfFeature, HandComputedValues) {
  // p1 at the origin with normal +z, p2 at (3, 0, 4) with normal +x: d = (3, 0, 4), |d| = 5,
  // angle(n1, d) = acos(4 / 5), angle(n2, d) = acos(3 / 5), angle(n1, n2) = 90 degrees.
  const PpfFeature f = compute_ppf(V(0, 0, 0), V(0, 0, 1), V(3, 0, 4), V(1, 0, 0));
  EXPECT_NEAR(f.distance_mm, 5.0f, 1e-6f);
  EXPECT_NEAR(f.angle_n1_d, std::acos(0.8f), 1e-6f);
  EXPECT_NEAR(f.angle_n2_d, std::acos(0.6f), 1e-6f);
  EXPECT_NEAR(f.angle_n1_n2, 0.5f * kPi, 1e-6f);
}

TEST(PpfFeature, AtanAngleIsExactNearZeroAndPi) {
  EXPECT_FLOAT_EQ(vector_angle(V(1, 0, 0), V(2, 0, 0)), 0.0f);
  EXPECT_NEAR(vector_angle(V(1, 0, 0), V(-1, 0, 0)), kPi, 1e-6f);
  EXPECT_NEAR(vector_angle(V(1, 0, 0), V(1, 1e-4f, 0)), 1e-4f, 1e-8f);  // acos would lose this
}

TEST(PpfFeature, CanonicalTransformMovesPointToOriginAndNormalOntoX) {
  for (const V& n : {V(0, 0, 1), V(-1, 0, 0), V(1, 0, 0), V(0.3f, -0.5f, 0.81f).normalized()}) {
    const V p(10, -4, 7);
    const Eigen::Isometry3f T = canonical_transform(p, n);
    EXPECT_LT((T * p).norm(), 1e-5f);
    EXPECT_LT((T.linear() * n - V::UnitX()).norm(), 1e-6f);
    EXPECT_NEAR(T.linear().determinant(), 1.0f, 1e-6f);
  }
}

TEST(PpfFeature, AlphaHandComputed) {
  // Reference at the origin with normal +x: the canonical transform is the identity, so alpha of
  // a partner is atan2(-z, y): (0, 1, 0) -> 0, (0, 0, 1) -> -90 deg, (5, 0, -2) -> +90 deg.
  const Eigen::Isometry3f T = canonical_transform(V::Zero(), V::UnitX());
  EXPECT_NEAR(planar_angle(T, V(0, 1, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(planar_angle(T, V(0, 0, 1)), -0.5f * kPi, 1e-6f);
  EXPECT_NEAR(planar_angle(T, V(5, 0, -2)), 0.5f * kPi, 1e-6f);
  // Normal +z: the shortest arc to +x is -90 deg about y, taking z -> x, x -> -z, y -> y.
  // Partner (1, 0, 0) -> (0, 0, -1) canonically: alpha = atan2(1, 0) = +90 deg.
  const Eigen::Isometry3f Tz = canonical_transform(V::Zero(), V::UnitZ());
  EXPECT_NEAR(planar_angle(Tz, V(1, 0, 0)), 0.5f * kPi, 1e-6f);
}

TEST(PpfFeature, ModelAndScenePairGiveTheirRelativePose) {
  // A model pair moved by a known pose: T_s^-1 R_x(alpha_m - alpha_s) T_m recovers the pose.
  const V m1(1, 2, 3), n1 = V(0.2f, 0.9f, -0.3f).normalized(), m2(-4, 6, 1);
  Eigen::Isometry3f P = Eigen::Isometry3f::Identity();
  P.linear() = Eigen::AngleAxisf(1.1f, V(0.3f, -0.4f, 0.86f).normalized()).toRotationMatrix();
  P.translation() = V(50, -20, 300);
  const V s1 = P * m1, sn1 = P.linear() * n1, s2 = P * m2;
  const Eigen::Isometry3f Tm = canonical_transform(m1, n1), Ts = canonical_transform(s1, sn1);
  const float alpha = planar_angle(Tm, m2) - planar_angle(Ts, s2);
  const Eigen::Isometry3f R = Ts.inverse() * Eigen::AngleAxisf(alpha, V::UnitX()) * Tm;
  EXPECT_LT((R.matrix() - P.matrix()).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(PpfFeature, QuantisationBinsAndRange) {
  PpfQuantisation q;
  q.distance_step_mm = 2.0;
  q.angle_bins = 30;
  q.distance_bins = 21;
  PpfFeature f{5.0f, 0.0f, kPi, 0.5f * kPi + 0.01f};
  QuantisedFeature qf;
  ASSERT_TRUE(quantise(f, q, qf));
  EXPECT_EQ(qf.distance, 2);
  EXPECT_NEAR(qf.distance_fraction, 0.5f, 1e-6f);
  // 12 degree bins: 0 -> 0, pi = 15 x 12 degrees -> 15 (the last of 16 feature angle bins),
  // 90.6 degrees -> 7.
  EXPECT_EQ(q.feature_angle_bins(), 16);
  EXPECT_EQ(qf.angle_n1_d, 0);
  EXPECT_EQ(qf.angle_n2_d, 15);
  EXPECT_EQ(qf.angle_n1_n2, 7);
  EXPECT_NEAR(qf.n1_n2_fraction, 0.5f + 0.01f / (kPi / 15.0f), 1e-4f);
  EXPECT_EQ(feature_key(qf, 16), ((2u * 16 + 0) * 16 + 15) * 16 + 7);
  EXPECT_EQ(q.key_count(), 21u * 16 * 16 * 16);
  f.distance_mm = 42.0f;  // beyond 21 bins of 2 mm
  EXPECT_FALSE(quantise(f, q, qf));
}

TEST(PpfFeature, NeighbourKeysTakeTheNearerSide) {
  PpfQuantisation q;
  q.distance_step_mm = 1.0;
  q.distance_bins = 10;
  q.angle_bins = 30;
  QuantisedFeature qf;
  qf.distance = 3, qf.distance_fraction = 0.9f;    // neighbour 4 (within 1/4 of the border)
  qf.angle_n1_d = 0, qf.n1_d_fraction = 0.1f;      // neighbour -1 does not exist
  qf.angle_n2_d = 10, qf.n2_d_fraction = 0.2f;     // neighbour 9 (within 1/4)
  qf.angle_n1_n2 = 12, qf.n1_n2_fraction = 0.7f;   // neighbour 13 only with fraction 0.5
  auto sorted = [](const uint32_t* k, int n) {
    std::vector<uint32_t> v(k, k + n);
    std::sort(v.begin(), v.end());
    return v;
  };
  uint32_t keys[16];
  ASSERT_EQ(neighbour_keys(qf, q, 0.0f, keys), 1);
  EXPECT_EQ(keys[0], feature_key(3, 0, 10, 12, 16));
  int n = neighbour_keys(qf, q, 0.25f, keys);
  EXPECT_EQ(sorted(keys, n), sorted(std::vector<uint32_t>{feature_key(3, 0, 10, 12, 16), feature_key(3, 0, 9, 12, 16),
                                                          feature_key(4, 0, 10, 12, 16), feature_key(4, 0, 9, 12, 16)}.data(), 4));
  n = neighbour_keys(qf, q, 0.5f, keys);
  ASSERT_EQ(n, 8);
  std::vector<uint32_t> want;
  for (int d : {3, 4})
    for (int a2 : {9, 10})
      for (int a3 : {12, 13}) want.push_back(feature_key(d, 0, a2, a3, 16));
  EXPECT_EQ(sorted(keys, n), sorted(want.data(), 8));
}

TEST(PpfFeature, AlphaBinsWrapAround) {
  EXPECT_EQ(alpha_bin(-kPi, 30), 0);
  EXPECT_EQ(alpha_bin(kPi - 1e-4f, 30), 29);
  EXPECT_EQ(alpha_bin(kPi, 30), 0);  // pi == -pi
  EXPECT_EQ(alpha_bin(0.0f, 30), 15);
  EXPECT_NEAR(alpha_bin_centre(15, 30), kPi / 30.0f, 1e-6f);
}

}  // namespace
}  // namespace binfuse::pose
