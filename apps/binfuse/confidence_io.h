// Shared by `binfuse confidence` and `binfuse train-inlier-model`: reading the inputs of the
// photometric confidence (SPEC §3) and writing float maps.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/io/robi.h"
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

// Ground-truth depth of view v of a ROBI scene for labels and evaluation. truth: "exact" (the
// simulator's Sim/Exact_Depth, ray-cast), "sprayed" (GT_Depth_Raw, as for real ROBI data) or
// "auto" (exact when present, else sprayed). Empty when the view has none.
DepthImage load_truth_depth(const io::RobiScene& scene, size_t view, const std::string& truth);
void check_truth_option(const std::string& truth);

// Simulator material map of view v (Sim/Material, 0 = nothing, 1 + index into the names) and
// the material names from Sim/scene.json; empty when the scene has none (real data).
struct MaterialMap {
  cv::Mat_<uint8_t> ids;
  std::vector<std::string> names;
};
MaterialMap load_material_map(const io::RobiScene& scene, size_t view);

// --window, --sigma, --shift-margin onto the config.
void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config);

}  // namespace binfuse::cli
