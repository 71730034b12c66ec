#include "binfuse/fusion/volume_parameters.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/fusion/incidence.h"

namespace binfuse::fusion {
namespace {

// What each volume method records, by hand from the header's list.
TEST(VolumeParameters, EachMethodRecordsTheSettingsOfItsUpdate) {
  IntegrationConfig integration;
  TsdfConfig tsdf;
  PsdfParams psdf;
  using P = VolumeParameters;
  EXPECT_EQ(volume_parameters(FusionMethod::Tsdf, integration, tsdf, psdf),
            (P{{"max_weight", "0"}, {"sdf_distance", "projective"}}));
  integration.distance = SdfDistance::incidence;
  integration.max_incidence_deg = 70.0;
  tsdf.max_weight = 64.0;
  EXPECT_EQ(volume_parameters(FusionMethod::TsdfWthr, integration, tsdf, psdf),
            (P{{"max_incidence_deg", "70"}, {"max_weight", "64"}, {"sdf_distance", "incidence"}}));
  psdf.kappa = 5.0;
  psdf.min_tau_mm = 0.2;
  EXPECT_EQ(volume_parameters(FusionMethod::Psdf, integration, tsdf, psdf),
            (P{{"kappa", "5"}, {"max_incidence_deg", "70"}, {"min_sigma_mm", "0.001"}, {"min_tau_mm", "0.2"},
               {"pi_clamp", "0.0001"}, {"sdf_distance", "incidence"}}));
  const P pi = volume_parameters(FusionMethod::PsdfConstPi, integration, tsdf, psdf);
  EXPECT_EQ(pi.at("constant_pi"), "0.5");
  EXPECT_EQ(pi.count("constant_tau_mm"), 0u);
  const P tau = volume_parameters(FusionMethod::PsdfConstTau, integration, tsdf, psdf);
  EXPECT_EQ(tau.at("constant_tau_mm"), "0.5");
  EXPECT_EQ(tau.count("min_tau_mm"), 0u);  // tau is the constant: no floor applies
  EXPECT_EQ(tau.count("constant_pi"), 0u);
}

// Recorded, then adopted into default configs: every value back bit for bit (also one that has no
// short decimal form).
TEST(VolumeParameters, AdoptedValuesEqualTheRecordedOnes) {
  IntegrationConfig integration;
  integration.distance = SdfDistance::incidence_projective_band;
  integration.max_incidence_deg = 0.1 + 0.2 + 60.0;
  TsdfConfig tsdf;
  PsdfParams psdf;
  psdf.kappa = 0.1 + 0.2;
  psdf.min_tau_mm = 1.0 / 3.0;
  psdf.pi_clamp = 3e-4;
  const VolumeParameters recorded = volume_parameters(FusionMethod::Psdf, integration, tsdf, psdf);
  IntegrationConfig i2;
  TsdfConfig t2;
  PsdfParams p2;
  adopt_volume_parameters(recorded, "v.bfv", i2, t2, p2);
  EXPECT_EQ(i2.distance, SdfDistance::incidence_projective_band);
  EXPECT_EQ(i2.max_incidence_deg, integration.max_incidence_deg);
  EXPECT_EQ(p2.kappa, psdf.kappa);
  EXPECT_EQ(p2.min_tau_mm, psdf.min_tau_mm);
  EXPECT_EQ(p2.pi_clamp, psdf.pi_clamp);
  EXPECT_EQ(p2.min_sigma_mm, psdf.min_sigma_mm);
  EXPECT_EQ(p2.constant_tau_mm, PsdfParams{}.constant_tau_mm);  // not recorded for psdf: left as it was
  TsdfConfig t3;
  t3.max_weight = 7.0;
  IntegrationConfig i3;
  PsdfParams p3;
  adopt_volume_parameters({}, "v.bfv", i3, t3, p3);  // a version-1 file: nothing changes
  EXPECT_EQ(t3.max_weight, 7.0);
  EXPECT_EQ(i3.distance, IntegrationConfig{}.distance);
}

// A setting this binfuse does not know, a value that is no number and one the library refuses are
// the file's fault: named by it.
TEST(VolumeParameters, UnknownOrUnusableSettingsNameTheFile) {
  auto refused = [](const VolumeParameters& p, const std::string& expected) {
    IntegrationConfig i;
    TsdfConfig t;
    PsdfParams s;
    try {
      adopt_volume_parameters(p, "saved/v.bfv", i, t, s);
      ADD_FAILURE() << "accepted " << expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "saved/v.bfv") << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused({{"colour", "1"}}, "the setting 'colour', which this binfuse does not know");
  refused({{"kappa", "five"}}, "kappa = 'five' is not a number");
  refused({{"kappa", "5x"}}, "kappa = '5x' is not a number");
  refused({{"kappa", ""}}, "is not a number");
  refused({{"kappa", "nan"}}, "is not a number");
  refused({{"kappa", "-1"}}, "unusable setting: kappa: kappa must be positive");
  refused({{"max_weight", "-2"}}, "unusable setting: max_weight");
  refused({{"max_incidence_deg", "95"}}, "unusable setting");
  refused({{"sdf_distance", "euclid"}}, "euclid");
}

}  // namespace
}  // namespace binfuse::fusion
