// The simulator's realism check as a simulated scene stores it (Sim/realism.json, realism.h), read
// back for `binfuse info`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace binfuse::sim {

// <scene_dir>/Sim/realism.json as format_realism's table; nullopt when the scene has none (a real
// scene). Throws binfuse::Error naming the file when it is not valid JSON or not a realism report.
std::optional<std::string> read_realism_table(const std::filesystem::path& scene_dir);

}  // namespace binfuse::sim
