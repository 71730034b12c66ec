#include "binfuse/fusion/volume_parameters.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/fusion/incidence.h"

namespace binfuse::fusion {
namespace {

std::string text(double value) { return fmt::format("{}", value); }  // shortest form that reads back exactly

// from_chars: the "C" locale's number whatever the process's locale (strtod would read "0.3" as 0
// under a comma-decimal locale), no leading spaces, no hex.
double number(const std::string& key, const std::string& value, const std::string& where) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), x);
  require(!value.empty() && ec == std::errc() && end == value.data() + value.size() && std::isfinite(x),
          "the volume parameter " + key + " = '" + value + "' is not a number", where,
          "the file is damaged; fuse the views again");
  return x;
}

}  // namespace

VolumeParameters volume_parameters(FusionMethod method, const IntegrationConfig& integration, const TsdfConfig& tsdf,
                                   const PsdfParams& psdf) {
  VolumeParameters p;
  p["sdf_distance"] = to_string(integration.distance);
  if (integration.distance != SdfDistance::projective) p["max_incidence_deg"] = text(integration.max_incidence_deg);
  if (!is_psdf(method)) {
    p["max_weight"] = text(tsdf.max_weight);
    return p;
  }
  const PsdfVariant variant = psdf_variant(method);
  p["kappa"] = text(psdf.kappa);
  p["min_sigma_mm"] = text(psdf.min_sigma_mm);
  p["pi_clamp"] = text(psdf.pi_clamp);
  if (variant != PsdfVariant::ConstantTau) p["min_tau_mm"] = text(psdf.min_tau_mm);
  if (variant == PsdfVariant::ConstantPi) p["constant_pi"] = text(psdf.constant_pi);
  if (variant == PsdfVariant::ConstantTau) p["constant_tau_mm"] = text(psdf.constant_tau_mm);
  return p;
}

void adopt_volume_parameters(const VolumeParameters& recorded, const std::string& where, IntegrationConfig& integration,
                             TsdfConfig& tsdf, PsdfParams& psdf) {
  for (const auto& [key, value] : recorded) {
    if (key == "sdf_distance") {
      try {
        integration.distance = sdf_distance_from_string(value, "sdf_distance");
      } catch (const Error&) {
        throw Error("the volume records sdf_distance = '" + value + "', which this binfuse does not know", where,
                    "resume it with the binfuse that wrote it, or fuse the views again");
      }
      continue;
    }
    double* field = key == "max_incidence_deg" ? &integration.max_incidence_deg
                    : key == "max_weight"      ? &tsdf.max_weight
                    : key == "kappa"           ? &psdf.kappa
                    : key == "min_sigma_mm"    ? &psdf.min_sigma_mm
                    : key == "pi_clamp"        ? &psdf.pi_clamp
                    : key == "min_tau_mm"      ? &psdf.min_tau_mm
                    : key == "constant_pi"     ? &psdf.constant_pi
                    : key == "constant_tau_mm" ? &psdf.constant_tau_mm
                                               : nullptr;
    require(field != nullptr, "the volume records the setting '" + key + "', which this binfuse does not know", where,
            "resume it with the binfuse that wrote it, or fuse the views again");
    *field = number(key, value, where);
  }
  // A recorded value the library would refuse as a parameter (a hand-made file) is the file's fault.
  try {
    integration.validate();
    validate_max_incidence(integration.max_incidence_deg);
    psdf.validate();
    require(tsdf.max_weight >= 0.0, "max weight must be >= 0 (0 = no cap)", "max_weight", "use 0");
  } catch (const Error& e) {
    throw Error("the volume records an unusable setting: " + e.where() + ": " + e.problem(), where,
                "the file is damaged; fuse the views again");
  }
}

}  // namespace binfuse::fusion
