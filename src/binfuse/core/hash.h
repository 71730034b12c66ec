// Integer hashing shared by the simulator's procedural patterns and noise (deterministic, no
// stored state) and anyone else who needs a well-mixed 64-bit value.
#pragma once

#include <cstdint>

namespace binfuse {

// SplitMix64 (Steele, Lea, Flood 2014): the golden-ratio increment followed by its finaliser.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace binfuse
