// Shared by `binfuse confidence` and `binfuse train-inlier-model`: reading the inputs of the
// photometric confidence (SPEC §3) and writing float maps.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "binfuse/core/image.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/stereo/confidence.h"

namespace binfuse::cli {

// --camera: a folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml, or one camera YAML for the left camera
// (the right camera then comes from right_camera, or is the left one: same principal point).
StereoRig read_rig(const std::string& camera, const std::string& right_camera);

// Depth in mm: 16-bit PNG (value x rig.depth_unit_mm) or float TIFF/EXR in mm.
DepthImage read_depth_any(const std::filesystem::path& path, double depth_unit_mm);
// Single-channel disparity image (8/16-bit PNG or float TIFF), values as stored.
cv::Mat read_disparity(const std::filesystem::path& path);

// Float image as TIFF (NaN kept), written atomically; the path must end in .tif or .tiff.
void write_float_tiff(const std::filesystem::path& path, const FloatImage& image);
// 8-bit colour PNG, written atomically.
void write_png(const std::filesystem::path& path, const cv::Mat& image);

// --window, --sigma, --shift-margin onto the config.
void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config);

}  // namespace binfuse::cli
