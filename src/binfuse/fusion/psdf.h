// PSDF fusion (SPEC §7, paper §III-C, after Vogiatzis & Hernandez 2011 and Dong et al. 2018): a
// per-voxel Gaussian x Beta posterior over the signed distance mu (variance sigma^2) and the
// inlier probability (Beta(a, b)), updated with each projective SDF observation F, its standard
// deviation tau and its prior inlier probability pi. It runs in the shared integration engine:
// only the voxel type and this policy differ from TSDF.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <bit>
#include <limits>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/fusion/method.h"

namespace binfuse::fusion {

struct PsdfVoxel {
  float mu = 0.0f;      // posterior mean of the signed distance, mm
  float sigma2 = 0.0f;  // posterior variance of the signed distance, mm^2
  float a = 0.0f;       // Beta(a, b) over the inlier probability
  float b = 0.0f;
  uint32_t count = 0;   // observations (0 = never observed)
};

// How tau and pi are chosen per observation (the paper's "Ours" and its two ablations).
enum class PsdfVariant {
  Ours,          // tau = geometric sigma_p(u) (SPEC §5), pi = inlier probability pi_k(u) (SPEC §4)
  ConstantPi,    // "psdf-const-pi": pi = a / (a + b) of the voxel (plain Vogiatzis), tau = sigma_p(u)
  ConstantTau,   // "psdf-const-tau": tau = constant_tau_mm, pi = pi_k(u)
};

// What a user chooses of the PSDF update (MethodConfig::psdf, the flags of `binfuse fuse`).
struct PsdfParams {
  // Beta prior strength of the first observation: a = kappa pi, b = kappa (1 - pi). 10: SPEC §7 (the
  // library's one default; bench-recon's train phase sweeps {5, 10, 20} and passes its choice).
  double kappa = 10.0;
  double constant_tau_mm = 0.5;    // tau of the ConstantTau variant
  // Floor on tau = sigma_p(u) of the Ours and ConstantPi variants, mm; 0 = none beyond the geometric
  // sigma's own floor (GeometricUncertaintyConfig::sigma_min_mm, 0.05 mm: SPEC §7 as written). Where
  // the local surface is smooth, sigma_p is far below the depth's real error (docs/evaluation.md, "Why
  // the PSDF's band error is above TSDF's": median tau 0.05 mm where the error along F is 0.18-0.22
  // mm rms), so such pixels outweigh the others by up to 25x; a floor at the sensor's measured noise
  // (SPEC §5: "default from the sensor's noise floor") bounds that. Pixels without a sigma stay out.
  double min_tau_mm = 0.0;
  double constant_pi = 0.5;        // pi used by ConstantPi for a voxel's first observation
  double min_sigma_mm = 1e-3;      // variance floor: sigma never drops below this (guard 4)
  double pi_clamp = 1e-4;          // pi is clamped to [pi_clamp, 1 - pi_clamp] (guard 1)

  // Throws binfuse::Error naming the field (kappa, constant_tau_mm, ...).
  void validate() const;
};

// The policy's whole configuration: the user's parameters and what follows from the method and the
// integration (MethodConfig::psdf_config derives both; tests and the push API set them directly).
struct PsdfConfig : PsdfParams {
  PsdfVariant variant = PsdfVariant::Ours;
  double truncation_mm = 1.5;      // t: the outlier density is uniform on [-t, t]

  void validate() const;           // PsdfParams::validate and truncation_mm > 0
};

// The constants of the update, in the float form the hot loop uses (derived once per policy).
struct PsdfUpdateConstants {
  float kappa = 10.0f;
  float var_floor = 1e-6f;    // min_sigma_mm^2
  float pi_lo = 1e-4f, pi_hi = 1.0f - 1e-4f;
  float uniform = 1.0f / 3.0f;  // outlier density 1 / (2 t)
  explicit PsdfUpdateConstants(const PsdfConfig& c)
      : kappa(static_cast<float>(c.kappa)),
        var_floor(static_cast<float>(c.min_sigma_mm * c.min_sigma_mm)),
        pi_lo(static_cast<float>(c.pi_clamp)),
        pi_hi(static_cast<float>(1.0 - c.pi_clamp)),
        uniform(static_cast<float>(0.5 / c.truncation_mm)) {}
};

// exp(x) for x <= 0 to float precision (relative error < 2e-7; Cody-Waite reduction x = n ln 2 + r,
// |r| <= ln 2 / 2, degree-6 polynomial, 2^n from the exponent bits), in plain arithmetic that the
// compiler vectorises, where std::exp is a libm call. Below -87 (exp < 2e-38) it returns
// exp(-87): the Gaussian term is then negligible beside the outlier term it is added to.
inline float exp_nonpositive(float x) {
  x = x > -87.0f ? x : -87.0f;
  const int n = static_cast<int>(x * 1.44269504088896341f - 0.5f);  // round to nearest for x <= 0
  const auto nf = static_cast<float>(n);
  const float r = (x - nf * 0.693359375f) + nf * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  return p * std::bit_cast<float>((n + 127) << 23);
}

// One PSDF observation step (SPEC §7): F with std tau and prior pi. Inline and in float: it runs
// once per voxel and view, the inner loop of PSDF fusion.
//
// The Beta moment match (SPEC §7 eqs. for f, e and a', b') is evaluated in closed form. With
// C1 + C2 = 1 and s = a + b:
//   f = (a + C1) / (s + 1),   e = (a + 1)(a + 2 C1) / ((s + 1)(s + 2)),
//   a' = f (e - f) / (f^2 - e) = (a + C1) K / D,   b' = a' (1 - f) / f = (b + C2) K / D,
//   K = a b + a C2 + b C1,   D = a b + a C2 (1 + C1) + b C1 (1 + C2) + 2 C1 C2.
// K and D are sums of positive terms, so float keeps full relative precision where the textbook
// form f - e / f subtracts two close numbers (and needed double).
// The posterior of an observed voxel (count > 0) after one observation F with variance tau2 and
// prior pi already clamped (guard 1): branch-free, so that PsdfPolicy::update_batch vectorises it.
struct PsdfPosterior {
  float mu, sigma2, a, b;
};
inline PsdfPosterior psdf_posterior(PsdfPosterior v, float F, float tau2, float pi, const PsdfUpdateConstants& k) {
  const float mu = v.mu, sigma2 = v.sigma2 > k.var_floor ? v.sigma2 : k.var_floor;
  // The Gaussian product with one division: s2 = sigma2 tau2 / (sigma2 + tau2),
  // m = (mu tau2 + F sigma2) / (sigma2 + tau2).
  const float inv_var = 1.0f / (sigma2 + tau2);
  const float s2 = sigma2 * tau2 * inv_var;
  const float m = (mu * tau2 + F * sigma2) * inv_var;
  const float d = F - mu;
  constexpr float kInvSqrt2Pi = 0.3989422804014327f;
  const float normal = exp_nonpositive(-0.5f * d * d * inv_var) * std::sqrt(inv_var) * kInvSqrt2Pi;
  // Unnormalised mixture weights c1 = pi N(F; mu, sigma2 + tau2), c2 = (1 - pi) U; S = c1 + c2 > 0
  // by guard 1. With C_i = c_i / S the Beta match's K / D = K' / D' for K' = K S^2, D' = D S^2
  // (below), so one reciprocal R = 1 / (S D') gives both 1 / S = D' R and K / D = K' S R.
  const float c1 = pi * normal;
  const float c2 = (1.0f - pi) * k.uniform;
  const float S = c1 + c2;
  const float a = v.a, b = v.b;
  const float abS2 = a * b * S * S;
  const float K2 = abS2 + (a * c2 + b * c1) * S;
  const float D2 = abS2 + a * c2 * (S + c1) + b * c1 * (S + c2) + 2.0f * c1 * c2;
  const float R = 1.0f / (S * D2);
  const float inv_S = D2 * R;
  const float C1 = c1 * inv_S, C2 = c2 * inv_S;
  const float mu_new = C1 * m + C2 * mu;
  // Guard 4: the variance of a mixture is >= 0 in exact arithmetic; rounding can make it slightly
  // negative, and it must never collapse below the sensor floor.
  const float mixture_var = C1 * (s2 + m * m) + C2 * (sigma2 + mu * mu) - mu_new * mu_new;
  const float s2_new = mixture_var > k.var_floor ? mixture_var : k.var_floor;
  // Guards 2 and 3: K, D > 0 whenever a, b > 0; a degenerate result keeps a and b.
  const float ratio = K2 * S * R;
  const float a_new = (a + C1) * ratio, b_new = (b + C2) * ratio;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Bitwise &, not &&: no branch, so the loop over a batch vectorises.
  const bool ok = (a_new > 0.0f) & (b_new > 0.0f) & (a_new < kInf) & (b_new < kInf);
  return {mu_new, s2_new, ok ? a_new : a, ok ? b_new : b};
}

// One step with tau2 = max(tau^2, var_floor) and pi already clamped to [pi_lo, pi_hi].
inline void psdf_update_prepared(PsdfVoxel& voxel, float F, float tau2, float pi, const PsdfUpdateConstants& k) {
  if (voxel.count == 0) {
    voxel.mu = F;
    voxel.sigma2 = tau2;
    voxel.a = k.kappa * pi;
    voxel.b = k.kappa * (1.0f - pi);
    voxel.count = 1;
    return;
  }
  const PsdfPosterior p = psdf_posterior({voxel.mu, voxel.sigma2, voxel.a, voxel.b}, F, tau2, pi, k);
  voxel.mu = p.mu;
  voxel.sigma2 = p.sigma2;
  voxel.a = p.a;
  voxel.b = p.b;
  ++voxel.count;
}

inline void psdf_update(PsdfVoxel& voxel, float F, float tau, float pi, const PsdfUpdateConstants& k) {
  // Guard 1: pi in [eps, 1 - eps], so the outlier term C2 never vanishes and C1 + C2 > 0 even when
  // the Gaussian term underflows far from mu.
  pi = std::min(std::max(pi, k.pi_lo), k.pi_hi);
  psdf_update_prepared(voxel, F, std::max(tau * tau, k.var_floor), pi, k);
}

// The same step with the configuration (for tests and one-off updates).
void psdf_update(PsdfVoxel& voxel, double F, double tau, double pi, const PsdfConfig& config);

// The update policy. sigma_mm and inlier_probability are per-pixel maps aligned with the depth
// image (either may be empty when the variant does not need it). A pixel whose sigma is not a
// positive finite number (no geometric estimate there) contributes no observation.
class PsdfPolicy {
 public:
  using Voxel = PsdfVoxel;
  PsdfPolicy(const PsdfConfig& config, const FloatImage& sigma_mm, const FloatImage& inlier_probability);

  void update(Voxel& voxel, float sdf_mm, size_t pixel_index) const {
    const float tau2 = pixel_[2 * pixel_index];
    if (std::isnan(tau2)) return;  // no sigma or no inlier probability at this pixel
    float pi = pixel_[2 * pixel_index + 1];
    if (constant_pi_variant_)  // the voxel's own inlier ratio (the plain Vogiatzis filter)
      pi = voxel.count > 0 ? std::min(std::max(voxel.a / (voxel.a + voxel.b), constants_.pi_lo), constants_.pi_hi) : pi;
    psdf_update_prepared(voxel, sdf_mm, tau2, pi, constants_);
  }

  // The same updates for n voxels of one block (local indices distinct), the form the integration
  // engine calls: the per-pixel look-ups and first observations run one by one, the posterior of
  // the observed voxels over structure-of-arrays in a loop the compiler vectorises. Bit-identical
  // to calling update() n times.
  void update_batch(Voxel* voxels, const uint32_t* local, const float* sdf_mm, const uint32_t* pixel_index,
                    size_t n) const;

  // What the update uses at a pixel (row * width + column): tau^2 (NaN: no observation) and pi (for
  // ConstantPi, the first observation's). For studies that record the observations
  // (bench/band_observation_study.cpp), so that they never rebuild this table on their own.
  float pixel_tau2(size_t pixel_index) const { return pixel_[2 * pixel_index]; }
  float pixel_pi(size_t pixel_index) const { return pixel_[2 * pixel_index + 1]; }

 private:
  PsdfConfig config_;
  PsdfUpdateConstants constants_;
  bool constant_pi_variant_ = false;
  // Per pixel (tau^2, pi), interleaved so that a voxel's update reads one cache line: tau^2 =
  // max(tau, min_tau_mm, min_sigma_mm)^2 from the sigma map (ConstantTau: constant_tau_mm), pi clamped (guard 1)
  // from the inlier probability map (ConstantPi: constant_pi, used for first observations);
  // tau^2 = NaN where the pixel gives no observation.
  std::vector<float> pixel_;
};

// Marching-cubes adapter (SPEC §8): an edge yields a vertex only when both voxels have converged,
// sigma < sigma_thr and a / (a + b) > pi_thr.
struct PsdfSurface {
  float sigma_threshold_mm = 1.0f;
  float inlier_threshold = 0.5f;
  static constexpr size_t kNumAttributes = 2;
  static constexpr const char* kAttributeNames[kNumAttributes] = {"sigma", "inlier_probability"};

  bool usable(const PsdfVoxel& v) const { return v.count > 0; }
  float sdf(const PsdfVoxel& v) const { return v.mu; }
  bool converged(const PsdfVoxel& v) const {
    return std::sqrt(v.sigma2) < sigma_threshold_mm && v.a / (v.a + v.b) > inlier_threshold;
  }
  bool edge_gate(const PsdfVoxel& v1, const PsdfVoxel& v2) const { return converged(v1) && converged(v2); }
  // Gate keys (marching_cubes.h): converged(v) is sqrt(sigma2) < sigma_thr and -(a / (a + b)) <
  // -pi_thr, the same float comparisons.
  static constexpr size_t kNumGateKeys = 2;
  void gate_keys(const PsdfVoxel& v, float* out) const {
    out[0] = std::sqrt(v.sigma2);
    out[1] = -(v.a / (v.a + v.b));
  }
  void attributes(const PsdfVoxel& v, float* out) const {
    out[0] = std::sqrt(v.sigma2);
    out[1] = v.a / (v.a + v.b);
  }
};

PsdfVariant psdf_variant(FusionMethod method);  // Error for the TSDF methods
PsdfVariant parse_psdf_variant(const std::string& name);  // "psdf" | "psdf-const-pi" | "psdf-const-tau"

}  // namespace binfuse::fusion
