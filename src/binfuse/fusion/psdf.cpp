#include "binfuse/fusion/psdf.h"

#include <algorithm>
#include <numbers>

#include "binfuse/core/error.h"

namespace binfuse::fusion {

void PsdfConfig::validate() const {
  require(std::isfinite(kappa) && kappa > 0.0, "kappa must be positive", "kappa", "the paper's default is 10");
  require(std::isfinite(constant_tau_mm) && constant_tau_mm > 0.0, "constant tau must be positive, mm",
          "constant_tau_mm", "use the sensor's typical depth noise, e.g. 0.5");
  require(constant_pi > 0.0 && constant_pi < 1.0, "constant pi must be in (0, 1)", "constant_pi", "use 0.5");
  require(std::isfinite(min_sigma_mm) && min_sigma_mm > 0.0, "sigma floor must be positive", "min_sigma_mm",
          "use e.g. 0.001");
  require(pi_clamp > 0.0 && pi_clamp < 0.5, "pi clamp must be in (0, 0.5)", "pi_clamp", "use 1e-4");
  require(std::isfinite(truncation_mm) && truncation_mm > 0.0, "truncation must be positive", "truncation_mm",
          "use the integration's truncation");
}

void psdf_update(PsdfVoxel& voxel, double F, double tau, double pi, const PsdfConfig& config) {
  // Guard 1: pi in [eps, 1 - eps], so the outlier term C2 never vanishes and C1 + C2 > 0 even when
  // the Gaussian term underflows far from mu.
  pi = std::clamp(pi, config.pi_clamp, 1.0 - config.pi_clamp);
  const double var_floor = config.min_sigma_mm * config.min_sigma_mm;
  const double tau2 = std::max(tau * tau, var_floor);
  if (voxel.count == 0) {
    voxel.mu = static_cast<float>(F);
    voxel.sigma2 = static_cast<float>(tau2);
    voxel.a = static_cast<float>(config.kappa * pi);
    voxel.b = static_cast<float>(config.kappa * (1.0 - pi));
    voxel.count = 1;
    return;
  }
  // The Gaussian part in float with reciprocals computed once (the hot path of PSDF fusion); the
  // Beta moment match, where f^2 - e is a small difference of close numbers, in double.
  const auto floor_f = static_cast<float>(var_floor);
  const float mu = voxel.mu, sigma2 = std::max(voxel.sigma2, floor_f);
  const auto tau2_f = static_cast<float>(tau2), F_f = static_cast<float>(F), pi_f = static_cast<float>(pi);
  const float inv_sigma2 = 1.0f / sigma2, inv_tau2 = 1.0f / tau2_f;
  const float s2 = 1.0f / (inv_sigma2 + inv_tau2);
  const float m = s2 * (mu * inv_sigma2 + F_f * inv_tau2);
  const float inv_var = 1.0f / (sigma2 + tau2_f);
  const float d = F_f - mu;
  constexpr float kInvSqrt2Pi = 0.3989422804014327f;
  const float normal = std::exp(-0.5f * d * d * inv_var) * std::sqrt(inv_var) * kInvSqrt2Pi;
  const auto uniform = static_cast<float>(0.5 / config.truncation_mm);
  float c1 = pi_f * normal;
  float c2 = (1.0f - pi_f) * uniform;
  const float inv_sum = 1.0f / (c1 + c2);  // c2 > 0 by guard 1
  c1 *= inv_sum;
  c2 *= inv_sum;
  const float mu_new = c1 * m + c2 * mu;
  // Guard 4: the variance of a mixture is >= 0 in exact arithmetic; rounding can make it slightly
  // negative, and it must never collapse below the sensor floor.
  const float s2_new = std::max(c1 * (s2 + m * m) + c2 * (sigma2 + mu * mu) - mu_new * mu_new, floor_f);

  const double a = voxel.a, b = voxel.b, C1 = c1, C2 = c2;
  const double inv_ab1 = 1.0 / (a + b + 1.0);
  const double inv_ab12 = inv_ab1 / (a + b + 2.0);
  const double f = (C1 * (a + 1.0) + C2 * a) * inv_ab1;
  const double e = (C1 * (a + 1.0) * (a + 2.0) + C2 * a * (a + 1.0)) * inv_ab12;
  // Guards 2 and 3: moment matching of the Beta. f > 0 whenever a > 0; the denominator
  // f - e / f = (f^2 - e) / f is <= 0 for any Beta (e >= f^2) and 0 only for a degenerate one:
  // then a and b are kept.
  double a_new = a, b_new = b;
  const double denominator = f - e / f;
  if (f > 1e-12 && std::abs(denominator) > 1e-15) {
    a_new = (e - f) / denominator;
    b_new = a_new * (1.0 - f) / f;
  }
  if (!(a_new > 0.0 && b_new > 0.0 && std::isfinite(a_new) && std::isfinite(b_new))) {
    a_new = a;
    b_new = b;
  }
  voxel.mu = mu_new;
  voxel.sigma2 = s2_new;
  voxel.a = static_cast<float>(a_new);
  voxel.b = static_cast<float>(b_new);
  ++voxel.count;
}

PsdfPolicy::PsdfPolicy(const PsdfConfig& config, const FloatImage& sigma_mm, const FloatImage& inlier_probability)
    : config_(config) {
  config_.validate();
  if (config_.variant != PsdfVariant::ConstantTau) {
    require(!sigma_mm.empty() && sigma_mm.isContinuous(), "the PSDF needs a geometric sigma map", "sigma map",
            "compute it with the geometry module (SPEC §5) or use the psdf-const-tau variant");
    sigma_ = sigma_mm.ptr<float>(0);
  }
  if (config_.variant != PsdfVariant::ConstantPi) {
    require(!inlier_probability.empty() && inlier_probability.isContinuous(),
            "the PSDF needs an inlier probability map", "inlier probability map",
            "compute it with the stereo module (SPEC §4) or use the psdf-const-pi variant");
    pi_ = inlier_probability.ptr<float>(0);
  }
  if (sigma_ != nullptr && pi_ != nullptr)
    require(sigma_mm.size() == inlier_probability.size(), "sigma and inlier probability maps differ in size",
            "sigma / inlier probability maps", "compute both from the same depth image");
}

PsdfVariant parse_psdf_variant(const std::string& name) {
  if (name == "psdf") return PsdfVariant::Ours;
  if (name == "psdf-const-pi") return PsdfVariant::ConstantPi;
  if (name == "psdf-const-tau") return PsdfVariant::ConstantTau;
  throw Error("unknown PSDF variant '" + name + "'", "--method", "use psdf, psdf-const-pi or psdf-const-tau");
}

}  // namespace binfuse::fusion
