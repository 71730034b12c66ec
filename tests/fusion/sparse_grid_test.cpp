#include "binfuse/fusion/sparse_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// A voxel whose default value is not all-zero bytes, so that an uninitialised block shows.
struct Marked {
  float value = 7.5f;
  uint32_t tag = 0xA5A5A5A5u;
};

TEST(SparseGrid, BatchAllocationAcrossChunksKeepsSlotsPointersAndDefaults) {
  // 32^3-voxel blocks of 8 bytes are 256 KB: 8 blocks per 2 MB chunk, so 1000 blocks span 125
  // chunks. Keys with repeats and blocks already present, against a std::unordered_map.
  SparseGrid<Marked> grid(GridConfig{0.5, 32});
  ASSERT_EQ(grid.voxels_per_block() * sizeof(Marked), size_t{256} << 10);
  grid.allocate_block({0, 0, 0});
  grid.block(0)[5].value = -1.0f;  // must survive the later allocations
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> c(-20, 20);
  std::vector<uint64_t> keys;
  for (int i = 0; i < 1400; ++i) keys.push_back(pack_block_index({c(rng), c(rng), c(rng) / 4}));
  keys.push_back(pack_block_index({0, 0, 0}));
  std::unordered_map<uint64_t, uint32_t> reference{{pack_block_index({0, 0, 0}), 0u}};
  std::vector<uint32_t> expected;
  for (uint64_t k : keys) expected.push_back(reference.emplace(k, static_cast<uint32_t>(reference.size())).first->second);
  const Marked* first = grid.block(0);
  const std::vector<uint32_t> slots = grid.allocate_blocks(keys);
  EXPECT_EQ(slots, expected);
  ASSERT_EQ(grid.num_blocks(), reference.size());
  ASSERT_GT(grid.num_blocks(), 900u);
  EXPECT_EQ(grid.block(0), first);  // slots never move
  EXPECT_EQ(grid.block(0)[5].value, -1.0f);
  // Every new block is default-initialised, lies where find_block says, and no two overlap.
  std::vector<std::pair<const Marked*, size_t>> spans;
  for (size_t s = 0; s < grid.num_blocks(); ++s) {
    const Marked* b = grid.block(s);
    EXPECT_EQ(grid.find_block(grid.block_indices()[s]), b);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b) % alignof(Marked), 0u);
    for (size_t v = 0; v < grid.voxels_per_block(); ++v)
      if (!(s == 0 && v == 5) && (b[v].value != 7.5f || b[v].tag != 0xA5A5A5A5u)) {
        ADD_FAILURE() << "block " << s << " voxel " << v << " not default-initialised";
        return;
      }
    spans.emplace_back(b, s);
  }
  std::sort(spans.begin(), spans.end());
  for (size_t i = 1; i < spans.size(); ++i)
    EXPECT_GE(spans[i].first - spans[i - 1].first, static_cast<std::ptrdiff_t>(grid.voxels_per_block()));
  // One block at a time agrees with the batch (the same slots in the same order).
  SparseGrid<Marked> single(GridConfig{0.5, 32});
  single.allocate_block({0, 0, 0});
  for (size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(single.allocate_block(unpack_block_index(keys[i])), slots[i]);
  EXPECT_EQ(single.block_indices(), grid.block_indices());
}

TEST(SparseGrid, RejectsNonsenseConfig) {
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{-1.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{std::nan(""), 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.5, 1}), Error);
}

}  // namespace
}  // namespace binfuse::fusion
