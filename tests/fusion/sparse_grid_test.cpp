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

// Voxels whose default value is not all-zero bytes, so that an uninitialised block shows: 8 bytes
// (32^3 blocks of 256 KB, 8 per 2 MB chunk) and 20 bytes like PsdfVoxel (8^3 blocks of 10 KB: 204
// per chunk and an 8 KB tail that no block may reach into).
struct Marked {
  float value = 7.5f;
  uint32_t tag = 0xA5A5A5A5u;
};
struct Marked20 {
  float value = 7.5f;
  float other[3] = {1.0f, 2.0f, 3.0f};
  uint32_t tag = 0xA5A5A5A5u;
};
bool is_default(const Marked& m) { return m.value == 7.5f && m.tag == 0xA5A5A5A5u; }
bool is_default(const Marked20& m) {
  return m.value == 7.5f && m.other[0] == 1.0f && m.other[1] == 2.0f && m.other[2] == 3.0f && m.tag == 0xA5A5A5A5u;
}

// Keys with repeats and a block already present, against a std::unordered_map; the new blocks
// span many chunks.
template <typename Voxel>
void check_batch_allocation(int block_size, size_t blocks_per_chunk) {
  SparseGrid<Voxel> grid(GridConfig{0.5, block_size});
  const size_t block = grid.voxels_per_block() * sizeof(Voxel);
  ASSERT_EQ((size_t{2} << 20) / block, blocks_per_chunk);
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
  const Voxel* first = grid.block(0);
  const std::vector<uint32_t> slots = grid.allocate_blocks(keys);
  EXPECT_EQ(slots, expected);
  ASSERT_EQ(grid.num_blocks(), reference.size());
  ASSERT_GT(grid.num_blocks(), 900u);
  EXPECT_EQ(grid.block(0), first);  // slots never move
  EXPECT_EQ(grid.block(0)[5].value, -1.0f);
  // Every new block is default-initialised up to its last voxel, lies where find_block says, and
  // no two overlap.
  std::vector<uintptr_t> starts;  // byte addresses: blocks of different chunks are different arrays
  for (size_t s = 0; s < grid.num_blocks(); ++s) {
    const Voxel* b = grid.block(s);
    EXPECT_EQ(grid.find_block(grid.block_indices()[s]), b);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b) % alignof(Voxel), 0u);
    for (size_t v = 0; v < grid.voxels_per_block(); ++v)
      if (!(s == 0 && v == 5) && !is_default(b[v])) {
        ADD_FAILURE() << "block " << s << " voxel " << v << " not default-initialised";
        return;
      }
    starts.push_back(reinterpret_cast<uintptr_t>(b));
  }
  std::sort(starts.begin(), starts.end());
  for (size_t i = 1; i < starts.size(); ++i)
    EXPECT_GE(starts[i] - starts[i - 1], block);
  // Memory: whole chunks, ceil(blocks / blocks_per_chunk) of 2 MB, plus the bookkeeping.
  const size_t chunks = (grid.num_blocks() + blocks_per_chunk - 1) / blocks_per_chunk;
  EXPECT_GE(grid.memory_bytes(), chunks * (size_t{2} << 20));
  EXPECT_LT(grid.memory_bytes(), chunks * (size_t{2} << 20) + 200 * grid.num_blocks());
  EXPECT_GE(grid.block_bytes() * blocks_per_chunk, size_t{2} << 20);
  // One block at a time agrees with the batch (the same slots in the same order).
  SparseGrid<Voxel> single(GridConfig{0.5, block_size});
  single.allocate_block({0, 0, 0});
  for (size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(single.allocate_block(unpack_block_index(keys[i])), slots[i]);
  EXPECT_EQ(single.block_indices(), grid.block_indices());
}

TEST(SparseGrid, BatchAllocationAcrossChunksKeepsSlotsPointersAndDefaults) {
  check_batch_allocation<Marked>(32, 8);
  check_batch_allocation<Marked20>(8, 204);
}

TEST(SparseGrid, RejectsNonsenseConfig) {
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{-1.0, 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{std::nan(""), 8}), Error);
  EXPECT_THROW(SparseGrid<Cell>(GridConfig{0.5, 1}), Error);
}

}  // namespace
}  // namespace binfuse::fusion
