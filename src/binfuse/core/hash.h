// Integer hashing shared by the simulator's procedural patterns and noise (deterministic, no
// stored state) and anyone else who needs a well-mixed 64-bit value.
#pragma once

#include <cstddef>
#include <cstdint>

namespace binfuse {

// SplitMix64 (Steele, Lea, Flood 2014): the golden-ratio increment followed by its finaliser.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// FNV-1a over bytes: the checksum of binfuse's binary files (volumes, observation cache).
inline uint64_t fnv1a(const char* data, size_t n, uint64_t h = 1469598103934665603ULL) {
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace binfuse
