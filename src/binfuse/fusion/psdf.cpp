#include "binfuse/fusion/psdf.h"

#include <algorithm>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/core/target_clones.h"

namespace binfuse::fusion {

void PsdfParams::validate() const {
  require(std::isfinite(kappa) && kappa > 0.0, "kappa must be positive", "kappa", "the paper's default is 10");
  require(std::isfinite(constant_tau_mm) && constant_tau_mm > 0.0, "constant tau must be positive, mm",
          "constant_tau_mm", "use the sensor's typical depth noise, e.g. 0.5");
  require(std::isfinite(min_tau_mm) && min_tau_mm >= 0.0, "the tau floor must be >= 0 mm (0 = none)", "min_tau_mm",
          "use 0 (SPEC §7) or the sensor's depth noise, e.g. 0.2");
  require(constant_pi > 0.0 && constant_pi < 1.0, "constant pi must be in (0, 1)", "constant_pi", "use 0.5");
  require(std::isfinite(min_sigma_mm) && min_sigma_mm > 0.0, "sigma floor must be positive", "min_sigma_mm",
          "use e.g. 0.001");
  require(pi_clamp > 0.0 && pi_clamp < 0.5, "pi clamp must be in (0, 0.5)", "pi_clamp", "use 1e-4");
}

void PsdfConfig::validate() const {
  PsdfParams::validate();
  require(std::isfinite(truncation_mm) && truncation_mm > 0.0, "truncation must be positive", "truncation_mm",
          "use the integration's truncation");
}

void psdf_update(PsdfVoxel& voxel, double F, double tau, double pi, const PsdfConfig& config) {
  psdf_update(voxel, static_cast<float>(F), static_cast<float>(tau), static_cast<float>(pi),
              PsdfUpdateConstants(config));
}

PsdfPolicy::PsdfPolicy(const PsdfConfig& config, const FloatImage& sigma_mm, const FloatImage& inlier_probability)
    : config_(config), constants_(config), constant_pi_variant_(config.variant == PsdfVariant::ConstantPi) {
  config_.validate();
  const float* sigma = nullptr;
  const float* pi = nullptr;
  size_t pixels = 0;
  if (config_.variant != PsdfVariant::ConstantTau) {
    require(!sigma_mm.empty() && sigma_mm.isContinuous(), "the PSDF needs a geometric sigma map", "sigma map",
            "compute it with the geometry module (SPEC §5) or use the psdf-const-tau variant");
    sigma = sigma_mm.ptr<float>(0);
    pixels = sigma_mm.total();
  }
  if (config_.variant != PsdfVariant::ConstantPi) {
    require(!inlier_probability.empty() && inlier_probability.isContinuous(),
            "the PSDF needs an inlier probability map", "inlier probability map",
            "compute it with the stereo module (SPEC §4) or use the psdf-const-pi variant");
    pi = inlier_probability.ptr<float>(0);
    pixels = inlier_probability.total();
  }
  if (sigma != nullptr && pi != nullptr)
    require(sigma_mm.size() == inlier_probability.size(), "sigma and inlier probability maps differ in size",
            "sigma / inlier probability maps", "compute both from the same depth image");
  const auto tau_constant = static_cast<float>(config_.constant_tau_mm);
  const auto tau_floor = static_cast<float>(config_.min_tau_mm);
  const float pi_constant =
      std::min(std::max(static_cast<float>(config_.constant_pi), constants_.pi_lo), constants_.pi_hi);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  pixel_.resize(2 * pixels);
  for (size_t i = 0; i < pixels; ++i) {
    const float tau = sigma != nullptr ? sigma[i] : tau_constant;
    const float p = pi != nullptr ? pi[i] : pi_constant;
    const bool usable = tau > 0.0f && tau < inf && !std::isnan(p);
    // The floor applies to pixels with a sigma only (a 0 / NaN sigma is "no estimate", not "exact").
    const float floored = sigma != nullptr ? std::max(tau, tau_floor) : tau;
    pixel_[2 * i] = usable ? std::max(floored * floored, constants_.var_floor) : nan;
    pixel_[2 * i + 1] = usable ? std::min(std::max(p, constants_.pi_lo), constants_.pi_hi) : nan;
  }
}

namespace {

// The posterior of m observed voxels over structure-of-arrays, in place. Compiled twice on x86-64
// (AVX2 and the baseline SSE2) and picked at load time by the CPU: the same float operations in
// the same order either way (core/target_clones.h), so both give the same bits, only 8 lanes
// instead of 4 (Psdf.BatchUpdateIsBitIdenticalToOneUpdatePerVoxel compares the clone the CPU picks
// with the scalar update).
BINFUSE_TARGET_CLONES
void posterior_batch(float* __restrict mu, float* __restrict s2, float* __restrict a, float* __restrict b,
                     const float* __restrict F, const float* __restrict tau2, const float* __restrict pi, size_t m,
                     const PsdfUpdateConstants& k) {
  for (size_t j = 0; j < m; ++j) {
    const PsdfPosterior r = psdf_posterior({mu[j], s2[j], a[j], b[j]}, F[j], tau2[j], pi[j], k);
    mu[j] = r.mu, s2[j] = r.sigma2, a[j] = r.a, b[j] = r.b;
  }
}

}  // namespace

void PsdfPolicy::update_batch(Voxel* voxels, const uint32_t* local, const float* sdf_mm, const uint32_t* pixel_index,
                              size_t n) const {
  constexpr size_t kChunk = 256;
  alignas(32) float F[kChunk], tau2[kChunk], pi[kChunk], mu[kChunk], s2[kChunk], a[kChunk], b[kChunk];
  uint32_t slot[kChunk];
  for (size_t start = 0; start < n; start += kChunk) {
    const size_t end = std::min(n, start + kChunk);
    size_t m = 0;
    for (size_t i = start; i < end; ++i) {
      const size_t px = 2 * size_t{pixel_index[i]};
      const float t2 = pixel_[px];
      if (std::isnan(t2)) continue;  // no observation from this pixel
      Voxel& v = voxels[local[i]];
      float p = pixel_[px + 1];
      if (v.count == 0) {  // first observation: the prior, no posterior to compute
        psdf_update_prepared(v, sdf_mm[i], t2, p, constants_);
        continue;
      }
      if (constant_pi_variant_) p = std::min(std::max(v.a / (v.a + v.b), constants_.pi_lo), constants_.pi_hi);
      slot[m] = local[i];
      F[m] = sdf_mm[i];
      tau2[m] = t2;
      pi[m] = p;
      mu[m] = v.mu, s2[m] = v.sigma2, a[m] = v.a, b[m] = v.b;
      ++m;
    }
    posterior_batch(mu, s2, a, b, F, tau2, pi, m, constants_);
    for (size_t j = 0; j < m; ++j) {
      Voxel& v = voxels[slot[j]];
      v.mu = mu[j], v.sigma2 = s2[j], v.a = a[j], v.b = b[j];
      ++v.count;
    }
  }
}

PsdfVariant psdf_variant(FusionMethod method) {
  switch (method) {
    case FusionMethod::Psdf: return PsdfVariant::Ours;
    case FusionMethod::PsdfConstPi: return PsdfVariant::ConstantPi;
    case FusionMethod::PsdfConstTau: return PsdfVariant::ConstantTau;
    case FusionMethod::Tsdf:
    case FusionMethod::TsdfWthr: break;
  }
  throw Error("method " + to_string(method) + " is no PSDF variant", "variant", "use psdf, psdf-const-pi or psdf-const-tau");
}

PsdfVariant parse_psdf_variant(const std::string& name) {
  const auto m = find_fusion_method(name);
  if (!m || !is_psdf(*m))
    throw Error("unknown PSDF variant '" + name + "'", "variant", "use psdf, psdf-const-pi or psdf-const-tau");
  return psdf_variant(*m);
}

}  // namespace binfuse::fusion
