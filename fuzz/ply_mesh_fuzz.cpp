// PLY meshes (io::read_ply_mesh): ASCII and binary, any element / property layout.
#include "binfuse/io/ply.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = binfuse::fuzz::input_file("input.ply", data, size);
  return binfuse::fuzz::accept_errors([&] { (void)binfuse::io::read_ply_mesh(path); });
}
