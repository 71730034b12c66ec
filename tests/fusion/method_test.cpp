// The one table of fusion methods (fusion/method.h): names as the CLI, JSON and volume files
// spell them, labels for people, string <-> enum only through it, with a clear error; the one
// kappa default (SPEC §7); library errors name the library's fields, not CLI flags.
#include <gtest/gtest.h>

#include <set>

#include "binfuse/core/error.h"
#include "binfuse/fusion/method.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/scene_fusion.h"

namespace binfuse::fusion {
namespace {

TEST(FusionMethodTable, NamesAndLabelsInThePapersOrder) {
  // The names of SPEC §6 / §7 and of every results file so far, in the order of the paper's tables.
  const std::vector<std::string> names = {"tsdf", "tsdf-wthr", "psdf", "psdf-const-pi", "psdf-const-tau"};
  const std::vector<std::string> labels = {"TSDF", "TSDF w/ W_thr", "PSDF (ours)", "PSDF, constant pi (ablation)",
                                           "PSDF, constant tau (ablation)"};
  const std::vector<FusionMethod> all = all_fusion_methods();
  ASSERT_EQ(all.size(), names.size());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(to_string(all[i]), names[i]);
    EXPECT_EQ(method_label(all[i]), labels[i]);
    EXPECT_EQ(method_label(names[i]), labels[i]);
    EXPECT_EQ(fusion_method_from_string(names[i], "x"), all[i]);
  }
  EXPECT_EQ(fusion_method_names(), "tsdf, tsdf-wthr, psdf, psdf-const-pi, psdf-const-tau");
  // Not a method: the label is the name itself (a mesh's stem, a detection input).
  EXPECT_EQ(method_label("gt-mesh"), "gt-mesh");
  EXPECT_FALSE(find_fusion_method("TSDF").has_value());  // names are case-sensitive
}

TEST(FusionMethodTable, UnknownNameNamesTheWordWhereAndTheKnownNames) {
  try {
    fusion_method_from_string("psdf-const-sigma", "--method");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "--method");
    EXPECT_NE(e.problem().find("'psdf-const-sigma'"), std::string::npos) << e.what();
    EXPECT_NE(e.fix().find("psdf-const-tau"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_psdf_variant("tsdf"), Error);  // a method, but no PSDF variant
}

TEST(FusionMethodTable, PsdfFamilyVariantAndSharedVolume) {
  EXPECT_FALSE(is_psdf(FusionMethod::Tsdf));
  EXPECT_FALSE(is_psdf(FusionMethod::TsdfWthr));
  EXPECT_TRUE(is_psdf(FusionMethod::Psdf));
  EXPECT_TRUE(is_psdf(FusionMethod::PsdfConstPi));
  EXPECT_TRUE(is_psdf(FusionMethod::PsdfConstTau));
  EXPECT_EQ(volume_method(FusionMethod::TsdfWthr), FusionMethod::Tsdf);  // W_thr meshes the TSDF volume
  EXPECT_EQ(volume_method(FusionMethod::PsdfConstPi), FusionMethod::PsdfConstPi);
  EXPECT_EQ(psdf_variant(FusionMethod::Psdf), PsdfVariant::Ours);
  EXPECT_EQ(psdf_variant(FusionMethod::PsdfConstPi), PsdfVariant::ConstantPi);
  EXPECT_EQ(parse_psdf_variant("psdf-const-tau"), PsdfVariant::ConstantTau);
  EXPECT_THROW(psdf_variant(FusionMethod::TsdfWthr), Error);
}

TEST(FusionMethodTable, OneKappaDefaultTheSpecs) {
  // SPEC §7: "a = kappa*pi, b = kappa*(1-pi) with kappa = 10 (parameter)".
  EXPECT_EQ(PsdfConfig{}.kappa, 10.0);
  EXPECT_EQ(MethodConfig{}.psdf.kappa, 10.0);
  EXPECT_EQ(MethodConfig{}.method, FusionMethod::Tsdf);
}

TEST(FusionMethodTable, ThePolicyConfigIsDerivedFromTheMethodAndTheIntegration) {
  // The user sets kappa and the other PSDF parameters; the variant follows from the method and the
  // outlier band from the integration's truncation (no field of MethodConfig holds them twice).
  MethodConfig c;
  c.method = FusionMethod::PsdfConstTau;
  c.integration.truncation_mm = 2.25;
  c.psdf.kappa = 7.0;
  c.psdf.constant_tau_mm = 0.8;
  c.psdf.min_tau_mm = 0.25;
  c.psdf.pi_clamp = 1e-3;
  const PsdfConfig p = c.psdf_config();
  EXPECT_EQ(p.variant, PsdfVariant::ConstantTau);
  EXPECT_EQ(p.truncation_mm, 2.25);
  EXPECT_EQ(p.kappa, 7.0);
  EXPECT_EQ(p.constant_tau_mm, 0.8);
  EXPECT_EQ(p.min_tau_mm, 0.25);
  EXPECT_EQ(p.pi_clamp, 1e-3);
  EXPECT_EQ(p.constant_pi, PsdfParams{}.constant_pi);
  c.method = FusionMethod::Psdf;
  EXPECT_EQ(c.psdf_config().variant, PsdfVariant::Ours);
  c.method = FusionMethod::PsdfConstPi;
  EXPECT_EQ(c.psdf_config().variant, PsdfVariant::ConstantPi);
  c.method = FusionMethod::TsdfWthr;
  EXPECT_THROW(c.psdf_config(), Error);  // a TSDF method has no PSDF policy
  PsdfConfig bad;
  bad.truncation_mm = 0.0;
  try {
    bad.validate();
    ADD_FAILURE() << "a zero truncation was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "truncation_mm");
  }
}

TEST(FusionMethodTable, LibraryErrorsNameTheFieldNotAFlag) {
  auto where_of = [](const MethodConfig& c) {
    try {
      c.validate();
    } catch (const Error& e) {
      return e.where();
    }
    return std::string("(no error)");
  };
  MethodConfig c;
  c.sigma_threshold_mm = -1.0;
  EXPECT_EQ(where_of(c), "sigma_threshold_mm");
  c = MethodConfig();
  c.inlier_threshold = 1.5;
  EXPECT_EQ(where_of(c), "inlier_threshold");
  c = MethodConfig();
  c.grid.voxel_size_mm = 0.0;
  EXPECT_EQ(where_of(c), "voxel_size_mm");
  c = MethodConfig();
  c.grid.block_size = 1;
  EXPECT_EQ(where_of(c), "block_size");
  c = MethodConfig();
  c.integration.truncation_mm = -2.0;
  EXPECT_EQ(where_of(c), "truncation_mm");
  c = MethodConfig();
  c.tsdf.weight_threshold = 0.5;
  EXPECT_EQ(where_of(c), "weight_threshold");
  c = MethodConfig();
  c.tsdf.max_weight = -1.0;
  EXPECT_EQ(where_of(c), "max_weight");
  c = MethodConfig();
  c.psdf.kappa = 0.0;
  EXPECT_EQ(where_of(c), "kappa");
  EXPECT_EQ(where_of(MethodConfig()), "(no error)");
}

TEST(MethodConfigValidation, ATruncationBandOfHundredsOfVoxelsIsRefused) {
  // A voxel size given in metres (0.0005 for 0.5 mm) with the default 1.5 mm truncation: a band
  // 3000 voxels deep. The limit is kMaxTruncationVoxels = 100 voxels.
  MethodConfig c;
  c.grid.voxel_size_mm = 0.0005;
  try {
    c.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "voxel_size_mm");
    EXPECT_NE(e.problem().find("3000 voxels deep"), std::string::npos) << e.what();
  }
  c.grid.voxel_size_mm = 0.01;  // 150 voxels
  EXPECT_THROW(c.validate(), Error);
  c.grid.voxel_size_mm = 0.02;  // 75 voxels: unusual, allowed
  EXPECT_NO_THROW(c.validate());
  c.grid.voxel_size_mm = 0.5;  // the paper's 3 voxels
  EXPECT_NO_THROW(c.validate());
}

// F11 (docs/reliability.md): a truncation thinner than one voxel (2 mm with 20 mm voxels gave 949
// triangles instead of 28,321) is refused naming both fields; one voxel is the least accepted.
TEST(MethodConfigValidation, ATruncationThinnerThanOneVoxelIsRefusedNamingBothFields) {
  MethodConfig c;
  c.grid.voxel_size_mm = 20.0;
  c.integration.truncation_mm = 2.0;
  try {
    c.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "truncation_mm / voxel_size_mm");
    EXPECT_EQ(e.problem(),
              "the truncation 2 mm is thinner than one voxel of 20 mm (0.1 voxels): most voxels next to the surface "
              "then get no distance and the mesh is full of holes");
    EXPECT_EQ(e.fix(), "give a truncation of at least one voxel (20 mm here); the paper uses 3 voxels (1.5 mm with "
                       "0.5 mm voxels), 60 mm here");
  }
  c.integration.truncation_mm = 19.9;
  EXPECT_THROW(c.validate(), Error);
  c.integration.truncation_mm = 20.0;  // one voxel
  EXPECT_NO_THROW(c.validate());
  c.grid.voxel_size_mm = 0.3;  // 3 x 0.1 / 0.3 is one voxel up to rounding
  c.integration.truncation_mm = 3 * 0.1;
  EXPECT_NO_THROW(c.validate());
  // The function the Python module calls, alone.
  EXPECT_THROW(validate_truncation_band(0.3, 0.5), Error);
  EXPECT_NO_THROW(validate_truncation_band(1.5, 0.5));
  EXPECT_THROW(validate_truncation_band(1.5, 0.0005), Error);  // 3000 voxels deep
}

// A list of methods (binfuse eval --methods): in the order given, empty items skipped, an unknown or
// repeated name refused with the caller's `where`.
TEST(FusionMethodTable, ListsKeepTheirOrderAndRefuseUnknownOrRepeatedNames) {
  EXPECT_EQ(fusion_methods_from_list("psdf,tsdf", "w"), (std::vector<FusionMethod>{FusionMethod::Psdf, FusionMethod::Tsdf}));
  EXPECT_EQ(fusion_methods_from_list("tsdf-wthr,,psdf-const-pi,", "w"),
            (std::vector<FusionMethod>{FusionMethod::TsdfWthr, FusionMethod::PsdfConstPi}));
  EXPECT_TRUE(fusion_methods_from_list("", "w").empty());
  for (const auto& [list, problem] : {std::pair{"tsdf,voxblox", "unknown fusion method 'voxblox'"},
                                      std::pair{"psdf,tsdf,psdf", "method 'psdf' is listed twice"}}) {
    try {
      fusion_methods_from_list(list, std::string("--methods ") + list);
      ADD_FAILURE() << list << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), std::string("--methods ") + list);
      EXPECT_EQ(e.problem(), problem);
    }
  }
}

}  // namespace
}  // namespace binfuse::fusion
