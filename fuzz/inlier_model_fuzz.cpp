// Inlier-model JSON (stereo::InlierModel::from_json, what InlierModel::load reads).
#include "binfuse/stereo/inlier_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  return binfuse::fuzz::accept_errors([&] {
    const auto m = binfuse::stereo::InlierModel::from_json(text, "fuzz input");
    (void)m.to_json();
  });
}
