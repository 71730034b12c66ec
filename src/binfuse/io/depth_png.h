// Image files of the ROBI layout (SPEC §2.1): 16-bit depth PNGs (value x depth_unit = mm, 0 = no
// depth) and 8-bit grey stereo images (BMP or PNG).
//
// Invalid depth, decided here and documented in docs/data-format.md:
//  - reading: a PNG value of 0 becomes 0 mm (invalid); any other value v becomes v * depth_unit_mm.
//  - writing: 0, NaN, +-inf and negative depths are invalid and written as 0; they are counted and
//    the counts logged (spdlog warning for NaN/inf/negative, which usually mean an upstream bug).
//    A depth above 65535 units cannot be stored and is a binfuse::Error.
//  - an image with no valid depth at all is allowed (an empty view) and reported by a warning.
#pragma once

#include <cstddef>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "binfuse/core/image.h"

namespace binfuse::io {

// 16-bit single-channel PNG -> float mm. Throws binfuse::Error naming the file when it is missing,
// not a PNG (garbage header), truncated/undecodable, or not 16-bit single-channel.
DepthImage read_depth_png(const std::filesystem::path& path, double depth_unit_mm);

// float mm -> 16-bit PNG, value = round(depth / depth_unit_mm); invalid (0 / NaN / inf / <= 0) -> 0.
// A valid depth that rounds to 0 units is written as 1 unit (it must stay valid). Depths above
// 65535 units throw binfuse::Error. The file is written atomically.
void write_depth_png(const std::filesystem::path& path, const DepthImage& depth_mm,
                     double depth_unit_mm);

// 8-bit grey image (BMP or PNG, by content). Colour images are converted to grey with a spdlog
// warning; 16-bit images are an Error. Throws binfuse::Error naming the file on any failure.
GrayImage read_gray_image(const std::filesystem::path& path);

// Writes an 8-bit grey image; the format follows the target's extension (.bmp or .png, exact and
// lossless). Atomic.
void write_gray_image(const std::filesystem::path& path, const GrayImage& image);

// Any image file OpenCV reads (PNG, BMP, TIFF, ...), decoded from memory as stored
// (IMREAD_UNCHANGED). A PNG, BMP or TIFF whose structure does not fit the file (a truncated
// download, for instance, or TIFF strips that run past the end) is refused before the decoder sees
// it, so that no decoder message comes before the error (docs/reliability.md, F13). Every reader here goes through it. Throws binfuse::Error naming
// the file (`what` names its kind: "disparity image", ...) when it is missing, a folder, empty,
// truncated or not decodable.
cv::Mat read_image_file(const std::filesystem::path& path, const std::string& what);

// Counts of the kinds of pixels in a depth image (used for reports and warnings).
struct DepthStatistics {
  size_t valid = 0;       // finite and > 0
  size_t zero = 0;        // exactly 0 (the "no depth" marker)
  size_t non_finite = 0;  // NaN or +-inf
  size_t negative = 0;    // finite and < 0
  size_t total() const { return valid + zero + non_finite + negative; }
};
DepthStatistics depth_statistics(const DepthImage& depth_mm);

// Returns the image with every invalid pixel (NaN, inf, <= 0) set to exactly 0.
DepthImage sanitize_depth(const DepthImage& depth_mm);

}  // namespace binfuse::io
