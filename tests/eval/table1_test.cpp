// Table 1 pooling against hand-computed sums.
#include "binfuse/eval/table1.h"

#include <gtest/gtest.h>

namespace binfuse::eval {
namespace {

nlohmann::json scene(const std::string& bin, const std::string& category, double mean, int inliers, int outliers,
                     int samples, int reached) {
  return {{"bin", bin},
          {"category", category},
          {"methods",
           {{"tsdf",
             {{"mean_distance_mm", mean},
              {"inliers", inliers},
              {"outliers", outliers},
              {"evaluated_vertices", inliers + outliers},
              {"truth_samples", samples},
              {"truth_samples_reached", reached},
              {"convergence", {{{"views", 8}, {"mean_abs_error_mm", mean}}}}}}}}};
}

TEST(Table1, PoolsScenesByBinAndCategory) {
  const std::vector<nlohmann::json> scenes = {scene("full", "High Gloss", 0.5, 100, 10, 1000, 900),
                                              scene("full", "high_gloss", 1.0, 300, 30, 1000, 500),
                                              scene("low", "large_size", 0.2, 100, 0, 500, 500)};
  const nlohmann::json t = make_table1(scenes);
  const auto& hg = t["full"]["high_gloss"]["tsdf"];
  EXPECT_DOUBLE_EQ(hg["mean_distance_mm"].get<double>(), (0.5 * 100 + 1.0 * 300) / 400.0);
  EXPECT_DOUBLE_EQ(hg["outlier_pct"].get<double>(), 100.0 * 40 / 2000);
  EXPECT_DOUBLE_EQ(hg["outlier_pct_of_vertices"].get<double>(), 100.0 * 40 / 440);
  EXPECT_DOUBLE_EQ(hg["completeness_pct"].get<double>(), 100.0 * 1400 / 2000);
  EXPECT_EQ(hg["scenes"], 2);
  const auto& total = t["total"]["all"]["tsdf"];
  EXPECT_EQ(total["scenes"], 3);
  EXPECT_DOUBLE_EQ(total["completeness_pct"].get<double>(), 100.0 * 1900 / 2500);
  EXPECT_FALSE(t["low"].contains("high_gloss"));

  const nlohmann::json c = make_convergence_table(scenes);
  EXPECT_DOUBLE_EQ(c["full"]["tsdf"][0]["mean_abs_error_mm"].get<double>(), 0.75);
  EXPECT_EQ(c["full"]["tsdf"][0]["scenes"], 2);
}

}  // namespace
}  // namespace binfuse::eval
