// Base64 (RFC 4648, standard alphabet, '=' padding) for inlining binary data into an HTML report:
// PNG images as data: URLs and little-endian Float32 / Uint32 arrays for the 3D viewer.
#pragma once

#include <cstddef>
#include <string>

namespace binfuse::report {

std::string base64_encode(const void* data, size_t bytes);
inline std::string base64_encode(const std::string& bytes) { return base64_encode(bytes.data(), bytes.size()); }

}  // namespace binfuse::report
