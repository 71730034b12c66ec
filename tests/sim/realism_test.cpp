#include "binfuse/sim/realism.h"

#include <gtest/gtest.h>

namespace binfuse::sim {
namespace {

TEST(Realism, SharesAndMedianFromHandCountedPixels) {
  // 2 x 3 image: five object pixels of one material, one bin pixel.
  DepthImage exact(2, 3, 500.0f);
  DepthImage raw(2, 3);
  raw << 500.1f, 0.0f, 501.5f,   // error 0.1, missing, 1.5
      497.0f, 500.3f, 400.0f;    // error 3.0, 0.3, (bin pixel, ignored)
  LabelImage labels(2, 3);
  labels << 1, 1, 2, 2, 3, 0;
  cv::Mat_<uint8_t> materials(2, 3, uint8_t{1});
  const std::vector<Material> table = {material_preset("chrome")};
  RealismReport r;
  r.add_view(raw, raw, exact, labels, materials, table);  // no right-visibility mask: all matchable
  const auto j = r.to_json();
  const auto& s = j["by_class"]["high_gloss"]["raw"];
  EXPECT_EQ(s["pixels"].get<int>(), 5);
  EXPECT_DOUBLE_EQ(s["missing_share"].get<double>(), 1.0 / 5);
  EXPECT_DOUBLE_EQ(s["error_above_1mm_share"].get<double>(), 2.0 / 5);
  EXPECT_DOUBLE_EQ(s["error_above_2mm_share"].get<double>(), 1.0 / 5);
  // Errors with depth: 0.1, 0.3, 1.5, 3.0 -> the median bin holds the second smallest (0.3).
  EXPECT_NEAR(s["median_error_mm"].get<double>(), 0.3, 0.011);
  EXPECT_TRUE(j["by_material"].contains("chrome"));
  EXPECT_NE(format_realism(j).find("chrome"), std::string::npos);
}

}  // namespace
}  // namespace binfuse::sim
