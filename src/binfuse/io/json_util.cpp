#include "binfuse/io/json_util.h"

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::io {

nlohmann::json read_json_file(const std::filesystem::path& path) {
  const std::string text = read_file_bytes(path, "JSON file");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("not valid JSON: ") + e.what(), path.string(),
                "repair or regenerate the file");
  }
}

void write_json_file(const std::filesystem::path& path, const nlohmann::json& value, int indent) {
  std::string text = value.dump(indent);
  text += '\n';
  write_bytes_atomically(path, text);
}

std::optional<std::string> optional_string(const nlohmann::json& j, const std::vector<std::string>& keys,
                                           const std::string& file, const std::string& fix) {
  const nlohmann::json* at = &j;
  std::string name;
  for (const std::string& key : keys) {
    // A level above the key that is there with another type is an error, not an absent entry.
    if (!name.empty())
      require(at->is_object(), "the entry '" + name + "' must be an object, not " + std::string(at->type_name()), file,
              fix);
    if (!at->is_object() || !at->contains(key)) return std::nullopt;
    at = &(*at)[key];
    name += (name.empty() ? "" : ".") + key;
  }
  require(at->is_string(), "the entry '" + name + "' must be a string, not " + std::string(at->type_name()), file, fix);
  return at->get<std::string>();
}

std::optional<std::vector<double>> optional_numbers(const nlohmann::json& j, const std::string& key, size_t count,
                                                    const std::string& file, const std::string& fix) {
  if (!j.is_object() || !j.contains(key)) return std::nullopt;
  const nlohmann::json& v = j[key];
  bool ok = v.is_array() && v.size() == count;
  std::vector<double> out;
  for (size_t i = 0; ok && i < count; ++i) {
    ok = v[i].is_number() && std::isfinite(v[i].get<double>());
    if (ok) out.push_back(v[i].get<double>());
  }
  require(ok, "the entry '" + key + "' must be " + std::to_string(count) + " finite numbers", file, fix);
  return out;
}

Pose pose_from_matrix_exact(const Eigen::Matrix4d& m, const std::string& where) {
  // Bit-exact when the rotation is orthonormal to rounding error: a pose written by binfuse
  // reads back identical (lossless ROBI round trip). Anything coarser is checked and
  // re-orthonormalised by pose_from_matrix.
  if (is_rigid(m, RigidityCheck{1e-12})) {
    Pose pose = Pose::Identity();
    pose.matrix() = m;
    return pose;
  }
  return pose_from_matrix(m, where);
}

Pose pose_from_json(const nlohmann::json& value, const std::string& where) {
  std::vector<double> numbers;
  const auto take = [&](const nlohmann::json& v) {
    require(v.is_number(), "pose entry is not a number", where,
            "write 16 numbers (row-major 4x4, mm)");
    numbers.push_back(v.get<double>());
  };
  require(value.is_array(), "pose is not an array", where, "write 16 numbers (row-major 4x4, mm)");
  if (value.size() == 4 && value[0].is_array()) {
    for (const auto& row : value) {
      require(row.is_array() && row.size() == 4, "pose rows must have 4 numbers", where,
              "write a 4x4 matrix or 16 numbers");
      for (const auto& v : row) take(v);
    }
  } else {
    require(value.size() == 16,
            "pose has " + std::to_string(value.size()) + " numbers instead of 16", where,
            "write 16 numbers (row-major 4x4, mm)");
    for (const auto& v : value) take(v);
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = numbers[static_cast<size_t>(r * 4 + c)];
  return pose_from_matrix_exact(m, where);
}

nlohmann::json pose_to_json(const Pose& pose) {
  nlohmann::json array = nlohmann::json::array();
  for (double v : pose_to_row_major(pose)) array.push_back(v);
  return array;
}

}  // namespace binfuse::io
