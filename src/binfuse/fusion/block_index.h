// Integer block coordinates of the sparse voxel grid and their packing into a 64-bit hash key.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace binfuse::fusion {

using BlockIndex = Eigen::Vector3i;  // block coordinates (voxel coordinates / block size, floored)
using VoxelIndex = Eigen::Vector3i;  // global voxel coordinates

// 21 bits per axis (signed): +-2^20 blocks, i.e. +-4 km at 0.5 mm voxels and 8^3 blocks.
inline constexpr int kBlockCoordinateBits = 21;
inline constexpr int32_t kBlockCoordinateLimit = (1 << (kBlockCoordinateBits - 1)) - 1;

inline uint64_t pack_block_index(const BlockIndex& b) {
  constexpr uint64_t mask = (uint64_t{1} << kBlockCoordinateBits) - 1;
  return (static_cast<uint64_t>(static_cast<uint32_t>(b.x())) & mask) |
         ((static_cast<uint64_t>(static_cast<uint32_t>(b.y())) & mask) << kBlockCoordinateBits) |
         ((static_cast<uint64_t>(static_cast<uint32_t>(b.z())) & mask) << (2 * kBlockCoordinateBits));
}

inline BlockIndex unpack_block_index(uint64_t key) {
  constexpr uint64_t mask = (uint64_t{1} << kBlockCoordinateBits) - 1;
  auto sign_extend = [](uint64_t v) {
    const auto u = static_cast<uint32_t>(v);
    const uint32_t sign_bit = 1u << (kBlockCoordinateBits - 1);
    return static_cast<int32_t>((u ^ sign_bit) - sign_bit);
  };
  return {sign_extend(key & mask), sign_extend((key >> kBlockCoordinateBits) & mask),
          sign_extend((key >> (2 * kBlockCoordinateBits)) & mask)};
}

// Floor division for negative coordinates.
inline int32_t floor_div(int32_t a, int32_t b) {
  const int32_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

}  // namespace binfuse::fusion
