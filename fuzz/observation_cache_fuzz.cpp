// Observation cache entries (fusion::decode_observation_entry, what ObservationCache::get reads):
// the first two bytes give the view's size (1-8 x 1-8 pixels), the rest is the entry's body, its
// checksum appended.
#include "binfuse/fusion/observation_cache.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const int rows = 1 + data[0] % 8, cols = 1 + data[1] % 8;
  const std::string bytes = binfuse::fuzz::with_checksum(data + 2, size - 2);
  return binfuse::fuzz::accept_errors([&] {
    binfuse::FloatImage sigma, pi, confidence;
    if (binfuse::fusion::decode_observation_entry(bytes, rows, cols, sigma, pi, confidence) &&
        (sigma.rows != rows || pi.cols != cols || confidence.empty()))
      __builtin_trap();  // decoded maps of the wrong size
  });
}
