// Sparse voxel grid: cubic voxel blocks (block_size^3 voxels, default 8^3) allocated on demand and
// found through a hash map (DESIGN.md: storage separate from integration separate from update
// policy). The grid knows nothing about TSDF or PSDF: Voxel is any default-constructible struct
// whose default value means "never observed".
//
// Geometry: voxel (i, j, k) has its centre at ((i, j, k) + 0.5) * voxel_size_mm in the world frame;
// block b holds the voxels b * block_size + [0, block_size)^3.
//
// Storage: blocks live in chunks of 2 MB (one allocation holds many blocks, aligned to 2 MB and,
// on Linux, marked for transparent huge pages; a block larger than 2 MB gets a chunk of whole 2 MB
// pages to itself), so allocating a view's new blocks costs a few allocations and page faults
// instead of one of each per 4 KB block; allocate_blocks() also initialises the new blocks on all
// cores. Slots and block pointers never move.
#pragma once

#include <Eigen/Core>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/fusion/block_hash_map.h"
#include "binfuse/fusion/block_index.h"

namespace binfuse::fusion {

inline constexpr int kMaxBlockSize = 32;  // GridConfig::block_size's upper limit

namespace detail {
inline constexpr size_t kChunkAlignment = size_t{2} << 20;  // one x86-64 huge page
// Memory for voxel chunks, aligned to 2 MB: on Linux its own anonymous mapping (outside the malloc
// heap, so that freed temporaries of the views stay reusable by the heap, and returned to the
// system when freed) marked for transparent huge pages; elsewhere aligned operator new. `bytes` is
// a multiple of kChunkAlignment. Throws std::bad_alloc when the system has no memory left.
void* allocate_chunk(size_t bytes);
void free_chunk(void* p, size_t bytes) noexcept;
}  // namespace detail

struct GridConfig {
  double voxel_size_mm = 0.5;  // SPEC §6 default (the paper's 0.5 mm)
  int block_size = 8;          // voxels per block edge (8^3 = 512 voxels per block)
  // Memory budget of the grid (voxel blocks and their index), MB; 0 = none. A view whose new
  // blocks would take the grid past it is refused by fusion::integrate with an Error naming the
  // voxel size and the memory it would need, or, with skip_views_over_budget, left out with a
  // warning (the volume stays as it was). Never the kernel's OOM killer.
  double max_memory_mb = 0.0;
  bool skip_views_over_budget = false;

  // Throws binfuse::Error naming the parameter when a value is unusable.
  void validate() const {
    require(std::isfinite(voxel_size_mm) && voxel_size_mm > 0.0,
            "voxel size must be a positive number of millimetres, got " + std::to_string(voxel_size_mm),
            "voxel_size_mm", "use for example 0.5 for bins, 10 for rooms");
    require(block_size >= 2 && block_size <= kMaxBlockSize,
            "block size must be between 2 and " + std::to_string(kMaxBlockSize) + " voxels, got " +
                std::to_string(block_size),
            "block_size", "the default 8 suits most scenes");
    require(std::isfinite(max_memory_mb) && max_memory_mb >= 0.0,
            "the memory budget must be a number of MB >= 0 (0 = none)", "max_memory_mb",
            "use e.g. 4096, or 0 for no budget");
  }
};

template <typename Voxel>
class SparseGrid {
 public:
  using VoxelType = Voxel;

  explicit SparseGrid(const GridConfig& config = {}) : config_(config) {
    config_.validate();
    voxel_size_ = static_cast<float>(config_.voxel_size_mm);
    block_size_ = config_.block_size;
    voxels_per_block_ = static_cast<size_t>(block_size_) * static_cast<size_t>(block_size_) *
                        static_cast<size_t>(block_size_);
  }

  const GridConfig& config() const { return config_; }
  float voxel_size() const { return voxel_size_; }
  int block_size() const { return block_size_; }
  size_t voxels_per_block() const { return voxels_per_block_; }
  size_t num_blocks() const { return block_indices_.size(); }
  size_t num_voxels() const { return num_blocks() * voxels_per_block_; }
  // What one more block costs: its share of a chunk (the chunk's bytes over the blocks it holds, so
  // the tail a chunk cannot use is charged too), its index and slot pointer, and its hash-map
  // entry (the map keeps at most half its slots filled: two 12-byte slots per block). The memory
  // budget adds this per new block to memory_bytes().
  size_t block_bytes() const {
    return (chunk_bytes() + blocks_per_chunk() - 1) / blocks_per_chunk() + sizeof(BlockIndex) + sizeof(Voxel*) + 2 * 12;
  }

  // Blocks in allocation order (deterministic: the integrator allocates in sorted key order).
  const std::vector<BlockIndex>& block_indices() const { return block_indices_; }
  Voxel* block(size_t slot) { return blocks_[slot]; }
  const Voxel* block(size_t slot) const { return blocks_[slot]; }

  // Slot of block b, or BlockHashMap::kNotFound.
  uint32_t find_slot(const BlockIndex& b) const { return map_.find(pack_block_index(b)); }
  Voxel* find_block(const BlockIndex& b) {
    const uint32_t s = find_slot(b);
    return s == BlockHashMap::kNotFound ? nullptr : blocks_[s];
  }
  const Voxel* find_block(const BlockIndex& b) const {
    const uint32_t s = find_slot(b);
    return s == BlockHashMap::kNotFound ? nullptr : blocks_[s];
  }
  // Allocates block b (voxels value-initialised) unless present; returns its slot.
  uint32_t allocate_block(const BlockIndex& b) {
    const size_t before = blocks_.size();
    const uint32_t slot = place_block(b);
    if (blocks_.size() != before) initialise_blocks(before, blocks_.size());
    return slot;
  }
  // The same for many blocks at once (slots[i] for keys[i], packed block indices; new blocks
  // appended in the order of keys): the new blocks' voxels are initialised in parallel, which is
  // where their memory is first touched.
  std::vector<uint32_t> allocate_blocks(std::span<const uint64_t> keys) {
    std::vector<uint32_t> slots(keys.size());
    const size_t before = blocks_.size();
    try {
      for (size_t i = 0; i < keys.size(); ++i) slots[i] = place_block(unpack_block_index(keys[i]));
    } catch (...) {
      initialise_blocks(before, blocks_.size());  // the blocks placed before the failure are usable
      throw;
    }
    initialise_blocks(before, blocks_.size());
    return slots;
  }

  // Index of a voxel inside its block: x fastest.
  size_t local_index(int x, int y, int z) const {
    return static_cast<size_t>((z * block_size_ + y) * block_size_ + x);
  }
  BlockIndex block_of(const VoxelIndex& v) const {
    return {floor_div(v.x(), block_size_), floor_div(v.y(), block_size_), floor_div(v.z(), block_size_)};
  }
  const Voxel* find_voxel(const VoxelIndex& v) const {
    const BlockIndex b = block_of(v);
    const Voxel* data = find_block(b);
    if (data == nullptr) return nullptr;
    const VoxelIndex l = v - b * block_size_;
    return data + local_index(l.x(), l.y(), l.z());
  }
  Voxel* find_voxel(const VoxelIndex& v) {
    return const_cast<Voxel*>(static_cast<const SparseGrid*>(this)->find_voxel(v));
  }
  // Centre of voxel v in world coordinates, mm.
  Eigen::Vector3f voxel_centre(const VoxelIndex& v) const {
    return (v.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * voxel_size_;
  }
  // Voxel that contains world point p.
  VoxelIndex voxel_containing(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f q = p / voxel_size_;
    return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
            static_cast<int>(std::floor(q.z()))};
  }

  // Bytes of voxel storage (whole chunks: with huge pages the first block of a chunk backs all of
  // it) plus hash map and block index bookkeeping.
  size_t memory_bytes() const {
    return chunks_.size() * chunk_bytes() + map_.memory_bytes() +
           block_indices_.capacity() * sizeof(BlockIndex) + blocks_.capacity() * sizeof(Voxel*);
  }

 private:
  static_assert(std::is_trivially_destructible_v<Voxel>, "chunks are freed without destroying voxels");
  static constexpr size_t kChunkAlignment = detail::kChunkAlignment;
  struct ChunkDeleter {
    size_t bytes = 0;
    void operator()(Voxel* p) const { detail::free_chunk(static_cast<void*>(p), bytes); }
  };

  // Gives b, when new, the next block of the current chunk (a new chunk when that is full) and
  // enters it in the map; its voxels are not initialised yet. When memory runs out (std::bad_alloc
  // from the chunk, a vector or the map) nothing of b has been recorded: the grid stays as it was,
  // but for an empty chunk it may have added (the next block goes there).
  uint32_t place_block(const BlockIndex& b) {
    require(b.cwiseAbs().maxCoeff() <= kBlockCoordinateLimit, "block coordinate out of range",
            "sparse grid", "the scene extends beyond +-2^20 blocks; use a larger voxel size");
    const uint64_t key = pack_block_index(b);
    if (const uint32_t found = map_.find(key); found != BlockHashMap::kNotFound) return found;
    if (chunks_.empty() || chunk_used_ == blocks_per_chunk()) {
      const size_t bytes = chunk_bytes();
      std::unique_ptr<Voxel, ChunkDeleter> chunk(static_cast<Voxel*>(detail::allocate_chunk(bytes)), ChunkDeleter{bytes});
      chunks_.push_back(std::move(chunk));  // strong guarantee: on failure `chunk` still frees it
      chunk_used_ = 0;
    }
    const auto next = static_cast<uint32_t>(blocks_.size());
    blocks_.push_back(chunks_.back().get() + chunk_used_ * voxels_per_block_);
    try {
      block_indices_.push_back(b);
      map_.insert(key, next);
    } catch (...) {  // undo what got in (each push_back either happened or left its vector alone)
      blocks_.pop_back();
      if (block_indices_.size() > blocks_.size()) block_indices_.pop_back();
      throw;
    }
    ++chunk_used_;
    return next;
  }
  // A chunk: one huge page, or as many whole ones as a larger block needs; and the blocks it holds.
  size_t chunk_bytes() const {
    const size_t block = voxels_per_block_ * sizeof(Voxel);
    return std::max<size_t>(1, (block + kChunkAlignment - 1) / kChunkAlignment) * kChunkAlignment;
  }
  size_t blocks_per_chunk() const { return chunk_bytes() / (voxels_per_block_ * sizeof(Voxel)); }
  void initialise_blocks(size_t begin, size_t end) {
    auto init = [&](size_t b0, size_t b1) {
      for (size_t s = b0; s < b1; ++s) std::uninitialized_value_construct_n(blocks_[s], voxels_per_block_);
    };
    if (end - begin < 64) {
      init(begin, end);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 32),
                      [&](const tbb::blocked_range<size_t>& r) { init(r.begin(), r.end()); });
  }

  GridConfig config_;
  float voxel_size_ = 0.5f;
  int block_size_ = 8;
  size_t voxels_per_block_ = 512;
  BlockHashMap map_;
  std::vector<BlockIndex> block_indices_;
  std::vector<Voxel*> blocks_;  // slot -> first voxel of the block, inside a chunk
  std::vector<std::unique_ptr<Voxel, ChunkDeleter>> chunks_;
  size_t chunk_used_ = 0;       // blocks placed in chunks_.back()
};

// The one walk over a grid's voxels: calls fn(slot, local, centre, voxel) for every voxel with
// keep(voxel) (e.g. observed, or usable by a surface), in block slot order and, inside a block, in
// local index order (x fastest); centre is the voxel's centre in world mm. Slots are stable:
// blocks are only ever appended.
template <typename Voxel, typename Keep, typename Fn>
void for_each_voxel(const SparseGrid<Voxel>& grid, Keep&& keep, Fn&& fn) {
  const int bs = grid.block_size();
  for (size_t slot = 0; slot < grid.num_blocks(); ++slot) {
    const Voxel* block = grid.block(slot);
    const BlockIndex b = grid.block_indices()[slot];
    for (int z = 0; z < bs; ++z)
      for (int y = 0; y < bs; ++y)
        for (int x = 0; x < bs; ++x) {
          const size_t local = grid.local_index(x, y, z);
          const Voxel& v = block[local];
          if (!keep(v)) continue;
          fn(static_cast<uint32_t>(slot), static_cast<uint32_t>(local), grid.voxel_centre(b * bs + VoxelIndex(x, y, z)),
             v);
        }
  }
}

}  // namespace binfuse::fusion
