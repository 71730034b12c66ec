#include "binfuse/pose/ppf_feature.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"

namespace binfuse::pose {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;
}  // namespace

float vector_angle(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

PpfFeature compute_ppf(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                       const Eigen::Vector3f& p2, const Eigen::Vector3f& n2) {
  const Eigen::Vector3f d = p2 - p1;
  return {d.norm(), vector_angle(n1, d), vector_angle(n2, d), vector_angle(n1, n2)};
}

Eigen::Isometry3f canonical_transform(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  // Rotation taking n onto +x: axis n x x = (0, n.z, -n.y), angle acos(n.x).
  const Eigen::Vector3f axis(0.0f, n.z(), -n.y());
  const float s = axis.norm();
  Eigen::Matrix3f R;
  if (s < 1e-7f) {
    R = n.x() >= 0.0f ? Eigen::Matrix3f::Identity()
                      : Eigen::Matrix3f(Eigen::AngleAxisf(kPi, Eigen::Vector3f::UnitZ()));
  } else {
    R = Eigen::AngleAxisf(std::atan2(s, n.x()), axis / s).toRotationMatrix();
  }
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = R;
  T.translation() = -(R * p);
  return T;
}

float planar_angle(const Eigen::Isometry3f& canonical_of_reference, const Eigen::Vector3f& p2) {
  const Eigen::Vector3f q = canonical_of_reference * p2;
  return std::atan2(-q.z(), q.y());
}

void PpfQuantisation::validate(const std::string& where) const {
  require(std::isfinite(distance_step_mm) && distance_step_mm > 0.0,
          "the PPF distance step must be positive", where + ".distance_step_mm",
          "use 0.05 x the model diameter");
  require(angle_bins >= 2 && angle_bins <= 360, "the PPF angle bin count must be in [2, 360]",
          where + ".angle_bins", "use 30 (12 degree bins)");
  require(distance_bins >= 1 && distance_bins <= 1000, "the PPF distance bin count must be in [1, 1000]",
          where + ".distance_bins", "use floor(d / step) + 1, 21 for step 0.05 d");
}

namespace {
// Bin index and fraction inside the bin of value v with `bins` bins of width `step` from 0.
inline int bin_of(float v, float step, int bins, float& fraction) {
  const float x = v / step;
  int b = static_cast<int>(std::floor(x));
  b = std::clamp(b, 0, bins - 1);
  fraction = std::clamp(x - static_cast<float>(b), 0.0f, 1.0f);
  return b;
}
}  // namespace

bool quantise(const PpfFeature& f, const PpfQuantisation& q, QuantisedFeature& out) {
  const float dstep = static_cast<float>(q.distance_step_mm);
  const float x = f.distance_mm / dstep;
  if (!(x < static_cast<float>(q.distance_bins))) return false;
  const float astep = 2.0f * kPi / static_cast<float>(q.angle_bins);
  const int A = q.feature_angle_bins();
  out.distance = bin_of(f.distance_mm, dstep, q.distance_bins, out.distance_fraction);
  out.angle_n1_d = bin_of(f.angle_n1_d, astep, A, out.n1_d_fraction);
  out.angle_n2_d = bin_of(f.angle_n2_d, astep, A, out.n2_d_fraction);
  out.angle_n1_n2 = bin_of(f.angle_n1_n2, astep, A, out.n1_n2_fraction);
  return true;
}

int neighbour_keys(const QuantisedFeature& f, const PpfQuantisation& q, float spread_fraction,
                   uint32_t keys[16]) {
  const int A = q.feature_angle_bins();
  if (!(spread_fraction > 0.0f)) {
    keys[0] = feature_key(f, A);
    return 1;
  }
  // Per dimension: the bin itself and the neighbour on the side the value is nearer to, when
  // the value lies within spread_fraction of that border and the neighbour exists.
  auto options = [spread_fraction](int b, float frac, int bins, int out[2]) {
    out[0] = b;
    int nb = -1;
    if (frac < spread_fraction && frac < 0.5f) nb = b - 1;
    else if (frac >= 1.0f - spread_fraction && frac >= 0.5f) nb = b + 1;
    if (nb < 0 || nb >= bins) return 1;
    out[1] = nb;
    return 2;
  };
  int d[2], a1[2], a2[2], a3[2];
  const int nd = options(f.distance, f.distance_fraction, q.distance_bins, d);
  const int n1 = options(f.angle_n1_d, f.n1_d_fraction, A, a1);
  const int n2 = options(f.angle_n2_d, f.n2_d_fraction, A, a2);
  const int n3 = options(f.angle_n1_n2, f.n1_n2_fraction, A, a3);
  int n = 0;
  for (int i = 0; i < nd; ++i)
    for (int j = 0; j < n1; ++j)
      for (int k = 0; k < n2; ++k)
        for (int l = 0; l < n3; ++l) keys[n++] = feature_key(d[i], a1[j], a2[k], a3[l], A);
  return n;
}

int alpha_bin(float alpha, int bins) {
  const float step = 2.0f * kPi / static_cast<float>(bins);
  int b = static_cast<int>(std::floor((alpha + kPi) / step));
  b %= bins;
  if (b < 0) b += bins;
  return b;
}

float alpha_bin_centre(int bin, int bins) {
  const float step = 2.0f * kPi / static_cast<float>(bins);
  return -kPi + (static_cast<float>(bin) + 0.5f) * step;
}

}  // namespace binfuse::pose
