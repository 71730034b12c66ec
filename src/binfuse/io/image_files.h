// Image files of the photometric confidence (SPEC §3) beyond the ROBI layout (depth_png.h): depth
// maps as 16-bit PNG or float TIFF, disparity maps as stored, float result maps as TIFF (NaN kept)
// and 8-bit pictures as PNG.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

#include "binfuse/core/image.h"

namespace binfuse::io {

// Depth in mm: a 16-bit PNG (value x depth_unit_mm, read_depth_png) or a one-channel float32
// TIFF / EXR in mm. Throws binfuse::Error naming the file otherwise.
DepthImage read_depth_any(const std::filesystem::path& path, double depth_unit_mm);
// Single-channel disparity image (8/16-bit PNG or float TIFF), values as stored.
cv::Mat read_disparity(const std::filesystem::path& path);

// Float image as TIFF (NaN kept), written atomically; the path must end in .tif or .tiff.
void write_float_tiff(const std::filesystem::path& path, const FloatImage& image);
// 8-bit (grey or colour) PNG, written atomically; the path must end in .png.
void write_png(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace binfuse::io
