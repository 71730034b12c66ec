#include "binfuse/io/sim_scene_file.h"

#include <nlohmann/json.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"

namespace binfuse::io {

std::filesystem::path sim_scene_file(const std::filesystem::path& scene_dir) { return scene_dir / "Sim" / "scene.json"; }

std::optional<Eigen::Vector3d> read_sim_bin_inner_mm(const std::filesystem::path& scene_dir) {
  const auto path = sim_scene_file(scene_dir);
  if (!std::filesystem::exists(path)) return std::nullopt;
  const std::string fix = kResimulateFix;
  const auto inner = optional_numbers(read_json_file(path), "bin_inner_mm", 3, path.string(), fix);
  if (!inner) return std::nullopt;
  const Eigen::Vector3d size((*inner)[0], (*inner)[1], (*inner)[2]);
  require((size.array() > 0.0).all(), "the entry 'bin_inner_mm' must be 3 positive numbers", path.string(), fix);
  return size;
}

}  // namespace binfuse::io
