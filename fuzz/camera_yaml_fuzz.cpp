// Camera YAML (io::read_camera_yaml: the Ensenso / OpenCV FileStorage layout).
#include "binfuse/io/camera_yaml.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = binfuse::fuzz::input_file("camera.yml", data, size);
  return binfuse::fuzz::accept_errors([&] { (void)binfuse::io::read_camera_yaml(path); });
}
