// extract_gated_mesh's refusals (its results: tests/eval/it_gated_surface_metrics_test.cpp, every
// gate against meshing that gate).
#include "binfuse/fusion/gated_mesh.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::fusion {
namespace {

TEST(GatedMesh, RefusesNoGatesTooManyGatesAndUnusableThresholds) {
  SparseGrid<PsdfVoxel> grid(GridConfig{});
  EXPECT_THROW(extract_gated_mesh(grid, {}), Error);
  EXPECT_THROW(extract_gated_mesh(grid, std::vector<SurfaceGate>(65)), Error);
  EXPECT_THROW(extract_gated_mesh(grid, {{0.0, 0.3}}), Error);
  EXPECT_THROW(extract_gated_mesh(grid, {{0.5, 1.0}}), Error);
  EXPECT_NO_THROW(extract_gated_mesh(grid, {{0.5, 0.3}}));
}

}  // namespace
}  // namespace binfuse::fusion
