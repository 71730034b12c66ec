#include "binfuse/sim/realism_file.h"

#include <fstream>

#include "binfuse/core/error.h"
#include "binfuse/sim/realism.h"

namespace binfuse::sim {

std::optional<std::string> read_realism_table(const std::filesystem::path& scene_dir) {
  const auto path = scene_dir / "Sim" / "realism.json";
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::ifstream in(path);
  try {
    return format_realism(nlohmann::json::parse(in));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("invalid JSON: ") + e.what(), path.string(), "re-run binfuse simulate");
  }
}

}  // namespace binfuse::sim
