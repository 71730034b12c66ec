// PSDF fusion (SPEC §7, paper §III-C, after Vogiatzis & Hernandez 2011 and Dong et al. 2018): a
// per-voxel Gaussian x Beta posterior over the signed distance mu (variance sigma^2) and the
// inlier probability (Beta(a, b)), updated with each projective SDF observation F, its standard
// deviation tau and its prior inlier probability pi. It runs in the shared integration engine:
// only the voxel type and this policy differ from TSDF.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "binfuse/core/image.h"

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

struct PsdfConfig {
  PsdfVariant variant = PsdfVariant::Ours;
  double kappa = 10.0;             // Beta prior strength of the first observation: a = kappa pi, b = kappa (1 - pi)
  double constant_tau_mm = 0.5;    // tau of the ConstantTau variant
  double constant_pi = 0.5;        // pi used by ConstantPi for a voxel's first observation
  double min_sigma_mm = 1e-3;      // variance floor: sigma never drops below this (guard 4)
  double pi_clamp = 1e-4;          // pi is clamped to [pi_clamp, 1 - pi_clamp] (guard 1)
  double truncation_mm = 1.5;      // t: the outlier density is uniform on [-t, t]

  void validate() const;
};

// One PSDF observation step on a voxel (exposed for tests): F with std tau and prior pi.
void psdf_update(PsdfVoxel& voxel, double F, double tau, double pi, const PsdfConfig& config);

// The update policy. sigma_mm and inlier_probability are per-pixel maps aligned with the depth
// image (either may be empty when the variant does not need it). A pixel whose sigma is not a
// positive finite number (no geometric estimate there) contributes no observation.
class PsdfPolicy {
 public:
  using Voxel = PsdfVoxel;
  PsdfPolicy(const PsdfConfig& config, const FloatImage& sigma_mm, const FloatImage& inlier_probability);

  void update(Voxel& voxel, float sdf_mm, size_t pixel_index) const {
    double tau = config_.constant_tau_mm;
    if (config_.variant != PsdfVariant::ConstantTau) {
      tau = sigma_[pixel_index];
      if (!(tau > 0.0 && std::isfinite(tau))) return;
    }
    double pi = config_.constant_pi;
    if (config_.variant == PsdfVariant::ConstantPi) {
      if (voxel.count > 0) pi = static_cast<double>(voxel.a) / (static_cast<double>(voxel.a) + voxel.b);
    } else {
      pi = pi_[pixel_index];
      if (!std::isfinite(pi)) return;
    }
    psdf_update(voxel, sdf_mm, tau, pi, config_);
  }

 private:
  PsdfConfig config_;
  const float* sigma_ = nullptr;
  const float* pi_ = nullptr;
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
  void attributes(const PsdfVoxel& v, float* out) const {
    out[0] = std::sqrt(v.sigma2);
    out[1] = v.a / (v.a + v.b);
  }
};

PsdfVariant parse_psdf_variant(const std::string& name);  // "psdf" | "psdf-const-pi" | "psdf-const-tau"

}  // namespace binfuse::fusion
