// Volume files (issue 6): a fused sparse grid saved to disk and loaded again, for every fusion
// method, so that more views can be fused into a saved volume later with the same result as
// fusing them all at once.
//
// Format (little endian), version 2:
//   "BINFUSEV" | u32 version | u32 method length | method bytes | u32 bytes per voxel |
//   u32 block size | f64 voxel size mm | f64 truncation mm |
//   u32 parameter count | count x (u32 key length | key | u32 value length | value) |
//   u64 block count | block count x (i32 x, i32 y, i32 z) | block count x block_size^3 voxels (raw
//   bytes) | u64 FNV-1a checksum of everything before it.
// The parameters (version 2) are the update settings that decided the voxels' values besides the
// grid and the truncation (volume_parameters.h: the SDF distance, TSDF's weight cap, the PSDF's
// kappa and tau floor, ...), as text, so that a resumed fusion cannot silently mix two update
// rules. What makes each view's observation (the inlier model, the geometric sigma's settings) is
// not recorded.
// Version 1 (no parameter list) is still read; its parameters are empty (unknown).
// The reader checks the magic, version, every size against the file length (before allocating
// anything) and the checksum, so a truncated or corrupted file is refused with an Error and never
// crashes it.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "binfuse/fusion/sparse_grid.h"

namespace binfuse::fusion {

struct VolumeHeader {
  std::string method;          // "tsdf", "psdf", ... (the voxel type follows from it)
  uint32_t voxel_bytes = 0;
  int block_size = 8;
  double voxel_size_mm = 0.0;
  double truncation_mm = 0.0;
  uint64_t num_blocks = 0;
  // Update settings, key -> value as text (empty for a version-1 file). Keys and values are at
  // most 64 / 256 bytes, at most 64 entries.
  std::map<std::string, std::string> parameters;
};

namespace detail {
std::string encode_volume(const VolumeHeader& header, const std::vector<BlockIndex>& blocks,
                          const std::vector<const void*>& block_data, size_t block_bytes);
// Parses and checks a file; on success `payload` points at the first voxel byte inside `bytes`.
VolumeHeader decode_volume(const std::string& bytes, const std::string& where, std::vector<BlockIndex>& blocks,
                           size_t& payload);
void write_volume_bytes(const std::filesystem::path& path, const std::string& bytes);
std::string read_volume_bytes(const std::filesystem::path& path);
}  // namespace detail

// `parameters`: the update settings to record (volume_parameters(); empty: none recorded).
template <typename Voxel>
void save_volume(const std::filesystem::path& path, const SparseGrid<Voxel>& grid, const std::string& method,
                 double truncation_mm, const std::map<std::string, std::string>& parameters = {}) {
  static_assert(std::is_trivially_copyable_v<Voxel>, "voxels are written as raw bytes");
  VolumeHeader header{method, static_cast<uint32_t>(sizeof(Voxel)), grid.block_size(), grid.config().voxel_size_mm,
                      truncation_mm, grid.num_blocks(), parameters};
  std::vector<const void*> data(grid.num_blocks());
  for (size_t s = 0; s < grid.num_blocks(); ++s) data[s] = grid.block(s);
  detail::write_volume_bytes(
      path, detail::encode_volume(header, grid.block_indices(), data, grid.voxels_per_block() * sizeof(Voxel)));
}

// Loads a volume saved with the same voxel type; throws binfuse::Error naming the file when it is
// not a binfuse volume, was written for another method (voxel size in bytes) or is damaged.
template <typename Voxel>
SparseGrid<Voxel> load_volume(const std::filesystem::path& path, VolumeHeader& header) {
  static_assert(std::is_trivially_copyable_v<Voxel>, "voxels are read as raw bytes");
  const std::string bytes = detail::read_volume_bytes(path);
  std::vector<BlockIndex> blocks;
  size_t payload = 0;
  header = detail::decode_volume(bytes, path.string(), blocks, payload);
  require(header.voxel_bytes == sizeof(Voxel),
          "the volume holds " + std::to_string(header.voxel_bytes) + "-byte voxels of method '" + header.method +
              "', not " + std::to_string(sizeof(Voxel)) + "-byte ones",
          path.string(), "load it with --method " + header.method);
  SparseGrid<Voxel> grid(GridConfig{header.voxel_size_mm, header.block_size});
  const size_t block_bytes = grid.voxels_per_block() * sizeof(Voxel);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const uint32_t slot = grid.allocate_block(blocks[b]);
    require(slot == b, "the volume lists block (" + std::to_string(blocks[b].x()) + ", " +
                           std::to_string(blocks[b].y()) + ", " + std::to_string(blocks[b].z()) + ") twice",
            path.string(), "the file is damaged; fuse the views again");
    std::memcpy(static_cast<void*>(grid.block(slot)), bytes.data() + payload + b * block_bytes, block_bytes);
  }
  return grid;
}

}  // namespace binfuse::fusion
