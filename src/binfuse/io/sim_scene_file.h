// Reads of the simulator's Sim/scene.json (written by sim/generator.cpp) that more than one module
// needs. Real ROBI data has no Sim/ folder: every read says so with nullopt, never an error.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>

namespace binfuse::io {

// What to do about a missing or malformed entry of Sim/scene.json (every reader's fix text).
inline constexpr const char* kResimulateFix = "re-simulate the scene with binfuse simulate";

// <scene_dir>/Sim/scene.json.
std::filesystem::path sim_scene_file(const std::filesystem::path& scene_dir);

// The bin's inner size in mm (x, y, z: floor at z = 0, centred on the origin), bin_inner_mm of
// Sim/scene.json. nullopt when the scene has no Sim/scene.json or the file has no such entry;
// throws binfuse::Error naming the file when it is not valid JSON or the entry is not 3 positive
// finite numbers.
std::optional<Eigen::Vector3d> read_sim_bin_inner_mm(const std::filesystem::path& scene_dir);

}  // namespace binfuse::io
