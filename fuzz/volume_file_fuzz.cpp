// Volume files (fusion::load_volume for both voxel types, and the recorded update settings as a
// resume adopts them); the input is the body, the checksum is appended.
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/fusion/volume_file.h"
#include "binfuse/fusion/volume_parameters.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace binfuse::fusion;
  const std::string bytes = binfuse::fuzz::with_checksum(data, size);
  const auto path = binfuse::fuzz::input_file("volume.bin", reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  binfuse::fuzz::accept_errors([&] {
    VolumeHeader h;
    (void)load_volume<TsdfVoxel>(path, h);
    IntegrationConfig integration;
    TsdfConfig tsdf;
    PsdfParams psdf;
    adopt_volume_parameters(h.parameters, path.string(), integration, tsdf, psdf);
  });
  return binfuse::fuzz::accept_errors([&] {
    VolumeHeader h;
    (void)load_volume<PsdfVoxel>(path, h);
  });
}
