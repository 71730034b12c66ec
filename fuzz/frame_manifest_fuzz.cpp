// Frame manifests (io::read_frame_manifest). The seed's frames f0.depth.png / f0.pose.txt exist in
// the harness's folder (their contents are not read here), so that the reader gets past its file
// checks; names of files that do not exist must be refused with an error, never crash.
#include "binfuse/io/frame_manifest.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool frames = [] {
    const uint8_t none[1] = {0};
    binfuse::fuzz::input_file("f0.depth.png", none, 1);
    binfuse::fuzz::input_file("f0.pose.txt", none, 1);
    return true;
  }();
  (void)frames;
  const auto path = binfuse::fuzz::input_file("manifest.json", data, size);
  return binfuse::fuzz::accept_errors([&] { (void)binfuse::io::read_frame_manifest(path); });
}
