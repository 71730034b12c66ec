// Simulation-only extras beside the ROBI layout (SPEC §2.1, §11), in <scene>/Sim/:
//   Exact_Depth/DEPTH_<view>.png   exact ray-cast depth of the left camera (uint16, depth_unit mm)
//   Mask/MASK_<view>.png           uint16 object labels: k = Object_k, 0 = bin, table or nothing
//   Material/MATERIAL_<view>.png   uint8: 0 = nothing, 1 + index into scene.json "materials"
//   visibility.json                per view and object: projected_px, visible_px, visib_fract
//   scene.json                     seed, object, bin, parts, materials, views (true and recorded
//                                  poses, elevation, distance, top-centre flag)
//   realism.json                   RealismReport
//   bin.stl                        the bin mesh (world frame), for exact ground-truth surfaces
// Every file is written atomically.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "binfuse/core/image.h"
#include "binfuse/core/mesh.h"

namespace binfuse::sim {

void write_sim_view(const std::filesystem::path& scene_dir, const std::string& view,
                    const DepthImage& exact_depth, const LabelImage& labels,
                    const cv::Mat_<uint8_t>& material_ids, double depth_unit_mm);
void write_sim_json(const std::filesystem::path& scene_dir, const std::string& file_name,
                    const nlohmann::json& value);
// Binary STL (mm), written atomically.
void write_stl(const std::filesystem::path& path, const Mesh& mesh);

// A preview strip for documentation and eyeballing: [left pattern image | raw depth (colour, near
// = warm, black = none) | depth error on object pixels (0 mm blue .. 3 mm and more red; black = no
// depth; grey = bin)], written as PNG to `path`.
void write_preview(const std::filesystem::path& path, const GrayImage& left, const DepthImage& raw,
                   const DepthImage& exact, const LabelImage& labels);

// Reading the extras back (for tests, evaluation and `binfuse info`).
LabelImage read_sim_mask(const std::filesystem::path& scene_dir, const std::string& view);
DepthImage read_sim_exact_depth(const std::filesystem::path& scene_dir, const std::string& view,
                                double depth_unit_mm);

}  // namespace binfuse::sim
