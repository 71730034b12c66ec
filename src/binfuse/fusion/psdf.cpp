#include "binfuse/fusion/psdf.h"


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
  psdf_update(voxel, static_cast<float>(F), static_cast<float>(tau), static_cast<float>(pi),
              PsdfUpdateConstants(config));
}

PsdfPolicy::PsdfPolicy(const PsdfConfig& config, const FloatImage& sigma_mm, const FloatImage& inlier_probability)
    : config_(config),
      constants_(config),
      constant_tau_(static_cast<float>(config.constant_tau_mm)),
      constant_pi_(static_cast<float>(config.constant_pi)) {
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
