#include "binfuse/io/material_map.h"

#include <nlohmann/json.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/sim_scene_file.h"

namespace binfuse::io {

MaterialMap load_material_map(const RobiScene& scene, size_t view) {
  MaterialMap m;
  const auto png = scene.scene_dir / "Sim" / "Material" / ("MATERIAL_" + scene.views[view].name + ".png");
  const auto json = sim_scene_file(scene.scene_dir);
  if (!std::filesystem::exists(png) || !std::filesystem::exists(json)) return m;
  const cv::Mat ids = read_image_file(png, "material map");
  require(!ids.empty() && ids.type() == CV_8UC1, "material map is not an 8-bit single-channel PNG", png.string(),
          "re-run binfuse simulate");
  try {
    const auto j = nlohmann::json::parse(read_file_bytes(json, "simulator scene file"));
    for (const auto& mat : j.at("materials")) m.names.push_back(mat.at("name").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("cannot read the materials: ") + e.what(), json.string(), "re-run binfuse simulate");
  }
  m.ids = ids;
  return m;
}

}  // namespace binfuse::io
