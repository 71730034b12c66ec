// The simulator's extras: Sim/scene.json or (first byte odd) Sim/visibility.json of a simulated
// scene replaced by the input, then the scene read as bench-detect and eval read it.
#include "scene_fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string file = data[0] % 2 == 0 ? "Sim/scene.json" : "Sim/visibility.json";
  return binfuse::fuzz::with_scene_file(file, data + 1, size - 1, binfuse::fuzz::read_scene_like_the_commands);
}
