#include "binfuse/geometry/scene_uncertainty.h"

#include "binfuse/core/error.h"
#include "binfuse/geometry/sigma_statistics.h"

namespace binfuse::geometry {

SceneUncertainty scene_uncertainty(const io::RobiScene& scene, const std::vector<size_t>& views,
                                   const GeometricUncertaintyConfig& config, const ViewUncertaintyCallback& on_view) {
  // N beyond what the scene's images can give a point is refused before any view is computed.
  config.validate_for_image(scene.rig.left.width, scene.rig.left.height, "GeometricUncertaintyConfig");
  for (const size_t v : views)
    require(v < scene.views.size(),
            "view index " + std::to_string(v) + " is out of range (the scene has " + std::to_string(scene.views.size()) +
                " views)",
            "views", "choose views with io::select_views");
  SceneUncertainty out;
  out.scene = scene.scene_dir.string();
  out.camera = scene.rig_source;
  for (const size_t v : views) {
    const GeometricUncertaintyResult r = geometric_uncertainty(scene.load_depth(v), scene.rig.left, config);
    ViewUncertainty u;
    u.view = v;
    u.name = scene.views[v].name;
    u.median_sigma_mm = median_sigma_mm(r.sigma_mm);
    u.stats = r.stats;
    out.views.push_back(u);
    if (on_view) on_view(out.views.back(), r);
  }
  return out;
}

nlohmann::json to_json(const SceneUncertainty& result, const GeometricUncertaintyConfig& config) {
  nlohmann::json j = {{"scene", result.scene},
                      {"camera", result.camera},
                      {"neighbours", config.neighbours},
                      {"form", to_string(config.form)},
                      {"direction", to_string(config.direction)},
                      {"sigma_min_mm", config.sigma_min_mm},
                      {"max_window_radius_px", config.max_window_radius_px},
                      {"views", nlohmann::json::array()}};
  for (const auto& v : result.views)
    j["views"].push_back({{"view", v.name}, {"median_sigma_mm", v.median_sigma_mm}, {"stats", to_json(v.stats)}});
  return j;
}

}  // namespace binfuse::geometry
