#include "binfuse/fusion/tsdf.h"

#include <gtest/gtest.h>

namespace binfuse::fusion {
namespace {

TEST(TsdfPolicy, RunningMeanMatchesHandComputedValues) {
  TsdfPolicy policy;
  TsdfVoxel v;
  policy.update(v, 1.0f, 0);
  EXPECT_FLOAT_EQ(v.sdf, 1.0f);
  EXPECT_FLOAT_EQ(v.weight, 1.0f);
  policy.update(v, -0.5f, 0);  // (1 - 0.5) / 2
  EXPECT_FLOAT_EQ(v.sdf, 0.25f);
  EXPECT_FLOAT_EQ(v.weight, 2.0f);
  policy.update(v, 1.5f, 0);   // (0.25 * 2 + 1.5) / 3
  EXPECT_FLOAT_EQ(v.sdf, 2.0f / 3.0f);
  EXPECT_FLOAT_EQ(v.weight, 3.0f);
}

TEST(TsdfPolicy, WeightCapMakesTheMeanForget) {
  TsdfConfig config;
  config.max_weight = 2.0;
  TsdfPolicy policy(config);
  TsdfVoxel v;
  policy.update(v, 0.0f, 0);
  policy.update(v, 0.0f, 0);
  policy.update(v, 1.5f, 0);  // (0 * 2 + 1.5) / 3, weight stays 2
  EXPECT_FLOAT_EQ(v.sdf, 0.5f);
  EXPECT_FLOAT_EQ(v.weight, 2.0f);
}

TEST(Tsdf, WeightThresholdRemovesExactlyTheUnderObservedVoxels) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  const uint32_t slot = grid.allocate_block({0, 0, 0});
  TsdfVoxel* voxels = grid.block(slot);
  size_t expected = 0;
  for (size_t i = 0; i < grid.voxels_per_block(); ++i) {
    voxels[i].weight = static_cast<float>(i % 5);  // 0, 1, 2, 3, 4
    voxels[i].sdf = 0.1f;
    if (i % 5 == 1 || i % 5 == 2) ++expected;
  }
  EXPECT_EQ(remove_voxels_below_weight(grid, 3.0f), expected);
  for (size_t i = 0; i < grid.voxels_per_block(); ++i) {
    const float w = static_cast<float>(i % 5);
    if (w >= 3.0f) {
      EXPECT_EQ(voxels[i].weight, w);
    } else {
      EXPECT_EQ(voxels[i].weight, 0.0f);
    }
  }
  TsdfSurface gate{3.0f};
  TsdfVoxel kept{0.1f, 3.0f}, dropped{0.1f, 2.0f};
  EXPECT_TRUE(gate.usable(kept));
  EXPECT_FALSE(gate.usable(dropped));
}

}  // namespace
}  // namespace binfuse::fusion
