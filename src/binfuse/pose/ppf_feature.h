// The point pair feature of Drost et al. 2010 ("Model globally, match locally") and its
// quantisation (SPEC §10.1).
//
// For two oriented points (p1, n1), (p2, n2) with d = p2 - p1:
//   F = (|d|, angle(n1, d), angle(n2, d), angle(n1, n2)),  angle(a, b) = atan2(|a x b|, a . b)
// (atan2 rather than acos: exact near 0 and pi, no clamping needed).
//
// The planar angle alpha: the canonical frame of a reference point moves p1 to the origin and
// rotates n1 onto +x. In that frame the partner p2 lies at some angle around the x axis; alpha is
// the rotation about +x that brings it into the half-plane y > 0, z = 0:
//   alpha = atan2(-z, y) of the canonicalised p2, in (-pi, pi].
// A model pair (m_r, m_i) and a scene pair (s_r, s_i) with the same feature are aligned by
//   T_scene_model = T_s^-1 * R_x(alpha_m - alpha_s) * T_m
// where T_m, T_s are the canonical transforms of the two reference points (canonical_transform).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

namespace binfuse::pose {

struct PpfFeature {
  float distance_mm = 0.0f;
  float angle_n1_d = 0.0f;   // rad, [0, pi]
  float angle_n2_d = 0.0f;   // rad, [0, pi]
  float angle_n1_n2 = 0.0f;  // rad, [0, pi]
};

// Angle between two vectors in [0, pi] by atan2(|a x b|, a . b); 0 when either is zero.
float vector_angle(const Eigen::Vector3f& a, const Eigen::Vector3f& b);

// F of the ordered pair (p1, n1) -> (p2, n2). Normals must be unit length.
PpfFeature compute_ppf(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                       const Eigen::Vector3f& p2, const Eigen::Vector3f& n2);

// The rigid transform that moves p to the origin and rotates the unit normal n onto +x
// (the rotation is the shortest arc; for n = -x a half turn about +z).
Eigen::Isometry3f canonical_transform(const Eigen::Vector3f& p, const Eigen::Vector3f& n);

// alpha of the partner p2 given the canonical transform of the reference point, in (-pi, pi].
float planar_angle(const Eigen::Isometry3f& canonical_of_reference, const Eigen::Vector3f& p2);

// Quantisation: distance step (mm, tau_d = 0.05 d by default) and the number of angle bins
// over a full turn, 2 pi / angle_bins wide (30: 12 degrees, SPEC §10.1 and Drost's n_angle).
// alpha in [-pi, pi) uses all of them; the feature angles lie in [0, pi] and use the first
// angle_bins / 2 + 1 (pi itself falls into bin angle_bins / 2 when angle_bins is even).
struct PpfQuantisation {
  double distance_step_mm = 1.0;
  int angle_bins = 30;
  int distance_bins = 21;  // floor(d / step) + 1: features of pairs farther than d have no key
  void validate(const std::string& where) const;
  int feature_angle_bins() const { return angle_bins / 2 + 1; }
  uint32_t key_count() const {
    const auto a = static_cast<uint32_t>(feature_angle_bins());
    return static_cast<uint32_t>(distance_bins) * a * a * a;
  }
};

// The four bin indices of a feature and the fractional position inside each bin (0..1), used to
// spread a vote to the nearer neighbouring bin.
struct QuantisedFeature {
  int distance = 0, angle_n1_d = 0, angle_n2_d = 0, angle_n1_n2 = 0;
  float distance_fraction = 0.5f, n1_d_fraction = 0.5f, n2_d_fraction = 0.5f, n1_n2_fraction = 0.5f;
};

// False when the distance lies beyond the last distance bin (pair farther than d).
bool quantise(const PpfFeature& f, const PpfQuantisation& q, QuantisedFeature& out);

// True for the bin of coplanar pairs: angle(n1, n2) in bin 0 and both angle(n, d) in the bin
// that holds 90 degrees.
inline bool is_coplanar(const QuantisedFeature& f, const PpfQuantisation& q) {
  const int right = q.angle_bins / 4;  // 90 degrees = angle_bins / 4 bins of 2 pi / angle_bins
  return f.angle_n1_n2 == 0 && f.angle_n1_d == right && f.angle_n2_d == right;
}

// Dense key of four bin indices (each in range), A = feature_angle_bins():
// ((d * A + a1) * A + a2) * A + a3.
inline uint32_t feature_key(int distance, int a1, int a2, int a3, int feature_angle_bins) {
  const auto a = static_cast<uint32_t>(feature_angle_bins);
  return ((static_cast<uint32_t>(distance) * a + static_cast<uint32_t>(a1)) * a +
          static_cast<uint32_t>(a2)) * a + static_cast<uint32_t>(a3);
}
inline uint32_t feature_key(const QuantisedFeature& f, int feature_angle_bins) {
  return feature_key(f.distance, f.angle_n1_d, f.angle_n2_d, f.angle_n1_n2, feature_angle_bins);
}

// The keys of the bin of f and, in each of the four dimensions, of the neighbour bin whose border
// lies within spread_fraction of a bin width from the value (0.5: always the nearer neighbour,
// up to 2^4 = 16 keys; 0.25: about 1.5^4 ~ 5 keys on average; 0: only the bin of f). Returns
// how many keys were written.
int neighbour_keys(const QuantisedFeature& f, const PpfQuantisation& q, float spread_fraction,
                   uint32_t keys[16]);

// alpha bin over [-pi, pi) with `bins` bins, and the bin centre angle.
int alpha_bin(float alpha, int bins);
float alpha_bin_centre(int bin, int bins);

}  // namespace binfuse::pose
