// Geometric uncertainty of the views of a ROBI scene (the library behind `binfuse uncertainty`):
// per chosen view the sigma map of its raw depth (SPEC §5, geometric_uncertainty.h) with the left
// camera, its median and the estimator's counts; to_json gives uncertainty_report.json.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/io/robi.h"

namespace binfuse::geometry {

struct ViewUncertainty {
  size_t view = 0;               // index into scene.views
  std::string name;
  double median_sigma_mm = 0.0;  // median_sigma_mm of the map (0: no estimate)
  GeometricUncertaintyStats stats;
};

struct SceneUncertainty {
  std::string scene;   // scene.scene_dir
  std::string camera;  // scene.rig_source: where the cameras came from
  std::vector<ViewUncertainty> views;  // in the order asked
};

// Called once per view with its maps, before the next view is computed (so a caller can write
// them without holding every map).
using ViewUncertaintyCallback = std::function<void(const ViewUncertainty&, const GeometricUncertaintyResult&)>;

// views: indices into scene.views (io::select_views), in the order to compute. Throws
// binfuse::Error naming "GeometricUncertaintyConfig.<field>" for a bad config (neighbours also for
// more than the scene's image size can give a point, validate_for_image), "views" for an index the
// scene lacks, and as scene.load_depth for a view's depth file.
SceneUncertainty scene_uncertainty(const io::RobiScene& scene, const std::vector<size_t>& views,
                                   const GeometricUncertaintyConfig& config, const ViewUncertaintyCallback& on_view = {});

// uncertainty_report.json: {scene, camera, neighbours, form, direction, sigma_min_mm,
// max_window_radius_px, views: [{view (its name), median_sigma_mm, stats}]}.
nlohmann::json to_json(const SceneUncertainty& result, const GeometricUncertaintyConfig& config);

}  // namespace binfuse::geometry
