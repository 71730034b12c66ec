// geometry/sigma_statistics against hand-computed values: the median over the positive pixels of
// small sigma maps (odd and even counts, no estimate at all) and the counts' JSON keys.
#include "binfuse/geometry/sigma_statistics.h"

#include <gtest/gtest.h>

namespace binfuse::geometry {
namespace {

FloatImage image(int rows, int cols, std::initializer_list<float> values) {
  FloatImage m(rows, cols);
  auto it = values.begin();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m(y, x) = *it++;
  return m;
}

TEST(SigmaStatistics, MedianOverThePixelsWithAnEstimate) {
  // Positive: 0.5 0.2 0.9 -> sorted 0.2 0.5 0.9, the middle one 0.5; the zeros are no estimate.
  EXPECT_FLOAT_EQ(static_cast<float>(median_sigma_mm(image(2, 3, {0.0f, 0.5f, 0.2f, 0.0f, 0.9f, 0.0f}))), 0.5f);
  // Even count: 0.4 0.1 0.3 0.2 -> sorted 0.1 0.2 0.3 0.4, element 4/2 = 2 is 0.3 (not the mean 0.25).
  EXPECT_FLOAT_EQ(static_cast<float>(median_sigma_mm(image(2, 2, {0.4f, 0.1f, 0.3f, 0.2f}))), 0.3f);
  EXPECT_FLOAT_EQ(static_cast<float>(median_sigma_mm(image(1, 1, {0.7f}))), 0.7f);
  EXPECT_EQ(median_sigma_mm(image(1, 3, {0.0f, 0.0f, 0.0f})), 0.0);
  EXPECT_EQ(median_sigma_mm(FloatImage()), 0.0);
}

TEST(SigmaStatistics, CountsAsJson) {
  GeometricUncertaintyStats s;
  s.points = 10, s.estimated = 7, s.too_few_neighbours = 1, s.degenerate = 2, s.ill_conditioned = 3;
  s.window_limited = 4, s.negative_clamped = 5, s.floored = 6;
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j.size(), 8u);
  EXPECT_EQ(j["points"], 10);
  EXPECT_EQ(j["estimated"], 7);
  EXPECT_EQ(j["too_few_neighbours"], 1);
  EXPECT_EQ(j["degenerate"], 2);
  EXPECT_EQ(j["ill_conditioned"], 3);
  EXPECT_EQ(j["window_limited"], 4);
  EXPECT_EQ(j["negative_clamped"], 5);
  EXPECT_EQ(j["floored"], 6);
}

}  // namespace
}  // namespace binfuse::geometry
