#include "binfuse/fusion/sparse_grid.h"

#include <gtest/gtest.h>

#include <random>
#include <unordered_map>

#include "binfuse/fusion/block_hash_map.h"

namespace binfuse::fusion {
namespace {

struct Cell {
  float value = 0.0f;
};

TEST(BlockIndex, PackUnpackRoundTripIncludingNegatives) {
  for (const BlockIndex& b : {BlockIndex(0, 0, 0), BlockIndex(-1, 2, -3), BlockIndex(kBlockCoordinateLimit, -kBlockCoordinateLimit, 7)})
    EXPECT_EQ(unpack_block_index(pack_block_index(b)), b);
  EXPECT_EQ(floor_div(-1, 8), -1);
  EXPECT_EQ(floor_div(-8, 8), -1);
  EXPECT_EQ(floor_div(-9, 8), -2);
  EXPECT_EQ(floor_div(7, 8), 0);
}

TEST(BlockHashMap, AgreesWithStdUnorderedMap) {
  BlockHashMap map;
  std::unordered_map<uint64_t, uint32_t> reference;
  std::mt19937_64 rng(3);
  for (uint32_t i = 0; i < 20000; ++i) {
    const uint64_t key = rng() % 5000;
    const uint32_t stored = map.insert(key, i);
    auto [it, inserted] = reference.emplace(key, i);
    EXPECT_EQ(stored, it->second);
  }
  EXPECT_EQ(map.size(), reference.size());
  for (uint64_t key = 0; key < 6000; ++key) {
    auto it = reference.find(key);
    EXPECT_EQ(map.find(key), it == reference.end() ? BlockHashMap::kNotFound : it->second);
  }
}

TEST(SparseGrid, VoxelAddressingAcrossNegativeBlocks) {
  SparseGrid<Cell> grid(GridConfig{0.5, 8});
  EXPECT_EQ(grid.block_of({-1, 0, 8}), BlockIndex(-1, 0, 1));
  EXPECT_EQ(grid.find_voxel({-1, 0, 8}), nullptr);
  grid.allocate_block({-1, 0, 1});
  Cell* c = grid.find_voxel({-1, 0, 8});
  ASSERT_NE(c, nullptr);
  c->value = 3.0f;
  // Local index of voxel (-1, 0, 8) in block (-1, 0, 1) is (7, 0, 0).
  EXPECT_EQ(grid.find_block({-1, 0, 1})[grid.local_index(7, 0, 0)].value, 3.0f);
  EXPECT_FLOAT_EQ(grid.voxel_centre({-1, 0, 8}).x(), -0.25f);
  EXPECT_EQ(grid.voxel_containing(Eigen::Vector3f(-0.01f, 0.2f, 4.1f)), VoxelIndex(-1, 0, 8));
  EXPECT_EQ(grid.allocate_block({-1, 0, 1}), 0u);  // already there
  EXPECT_EQ(grid.num_blocks(), 1u);
}

TEST(SparseGrid, RejectsNonsenseConfig) {
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{-1.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{std::nan(""), 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.5, 1}), Error);
}

}  // namespace
}  // namespace binfuse::fusion
