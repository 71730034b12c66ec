#include "binfuse/report/results_report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "test_support.h"

namespace binfuse::report {
namespace {

// results.md's Table 1 prose names the fusion settings of the run: the signed distance, and the
// PSDF's tau floor only when the run set one (a run without it fused with SPEC §7's tau).
TEST(ResultsMarkdown, ProseNamesTheDistanceAndATauFloorOnlyWhenSet) {
  test::TempDir dir;
  auto markdown_with = [&](const nlohmann::json& fusion) {
    const nlohmann::json j = {{"table1", nlohmann::json::object()},
                              {"recon_commit", "abc1234"},
                              {"recon_settings",
                               {{"parts", {"Gear"}}, {"full_bins", 1}, {"low_bins", 0}, {"train_per_bin", 0},
                                {"views", 4}, {"scale", 1.0}, {"seed", 7000}, {"truth_sample_spacing_mm", 0.25},
                                {"fusion", fusion}}}};
    io::write_json_file(dir / "results.json", j, 1);
    write_results_markdown(dir.path());
    return io::read_file_bytes(dir / "results.md", "results.md");
  };
  nlohmann::json fusion = {{"voxel_size_mm", 0.5}, {"truncation_mm", 1.5}, {"weight_threshold", 3.0},
                           {"sdf_distance", "incidence"}, {"max_incidence_deg", 75.0}};
  std::string md = markdown_with(fusion);
  EXPECT_NE(md.find("Commit `abc1234`"), std::string::npos) << md;
  EXPECT_NE(md.find("Fusion: 0.5 mm voxels, truncation 1.5 mm, incidence-scaled (F cos(theta), max 75.0 deg) signed "
                    "distance, W_thr 3.0; PSDF gate"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("tau floor"), std::string::npos) << md;
  fusion["min_tau_mm"] = 0.0;  // recorded but 0: SPEC §7
  EXPECT_EQ(markdown_with(fusion).find("tau floor"), std::string::npos);
  fusion["min_tau_mm"] = 0.2;
  md = markdown_with(fusion);
  EXPECT_NE(md.find("W_thr 3.0, PSDF tau floored at 0.2 mm (min_tau_mm, not in SPEC §7; the constant-tau ablation keeps its "
                    "constant); PSDF gate"),
            std::string::npos)
      << md;
}

}  // namespace
}  // namespace binfuse::report
