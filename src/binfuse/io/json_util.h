// Small JSON helpers shared by the ROBI reader/writer and the frame manifest: read a JSON file with
// a clear error, and convert poses to and from 16 row-major numbers.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/core/pose.h"

namespace binfuse::io {

// Parses a JSON file. Throws binfuse::Error naming the file when it is missing or not valid JSON.
nlohmann::json read_json_file(const std::filesystem::path& path);
// Writes JSON atomically (numbers with round-trip precision). indent < 0: one line.
void write_json_file(const std::filesystem::path& path, const nlohmann::json& value, int indent = -1);

// Typed reads of an optional entry of a JSON file's object (Sim/scene.json, for one): nothing when
// `j` is not an object or lacks the key (for a nested key such as {"part", "category"}: any level),
// and a binfuse::Error naming `file`, the key and `fix` when the entry is there with another type
// (a string; `count` finite numbers), or when a level above it is there and is not an object
// ("part": 7 for {"part", "category"}).
std::optional<std::string> optional_string(const nlohmann::json& j, const std::vector<std::string>& keys,
                                           const std::string& file, const std::string& fix);
std::optional<std::vector<double>> optional_numbers(const nlohmann::json& j, const std::string& key, size_t count,
                                                    const std::string& file, const std::string& fix);

// A pose from 16 numbers (row-major 4x4) or a nested 4x4 array. Throws binfuse::Error naming
// `where` when it has the wrong shape, a non-number, or is not rigid (pose_from_matrix). A matrix
// that is orthonormal to 1e-12 is taken bit-exactly (no re-orthonormalisation), so that a pose
// written by pose_to_json reads back identical.
Pose pose_from_json(const nlohmann::json& value, const std::string& where);
// 16 numbers, row-major.
nlohmann::json pose_to_json(const Pose& pose);

// A pose from a 4x4 matrix, bit-exact when already orthonormal to 1e-12, else pose_from_matrix.
Pose pose_from_matrix_exact(const Eigen::Matrix4d& m, const std::string& where);

}  // namespace binfuse::io
