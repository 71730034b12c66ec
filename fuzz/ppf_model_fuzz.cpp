// PPF model files (pose::load_ppf_model); the input is the body, the checksum is appended.
#include "binfuse/pose/ppf_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = binfuse::fuzz::with_checksum(data, size);
  const auto path = binfuse::fuzz::input_file("model.ppf", reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  return binfuse::fuzz::accept_errors([&] { (void)binfuse::pose::load_ppf_model(path); });
}
