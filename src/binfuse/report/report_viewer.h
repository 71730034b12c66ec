// The 3D viewer's data for one scene of the HTML report (the paper's Fig. 9 and Fig. 10): each
// fused mesh beside the truth, decimated for the browser, with per-vertex sigma, inlier
// probability and distance to the truth; and the detected poses as the part's surface points at
// each pose, marked correct or wrong (SPEC §10.2). Read by web/src/viewer.js.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/io/robi.h"
#include "binfuse/report/report_inputs.h"

namespace binfuse::report {

struct ViewerConfig {
  size_t max_triangles = 120000;     // per panel; larger meshes are decimated (vertex clustering)
  size_t model_points = 1500;        // surface samples of the part drawn at each pose
  size_t max_poses = 60;             // hypotheses drawn per input (highest score first)
  std::vector<std::string> methods = {"tsdf", "tsdf-wthr", "psdf"};  // panels, in this order, then the truth
  double distance_max_mm = 2.0;      // top of the distance colour scale
  double sigma_max_mm = 1.0;         // top of the sigma colour scale
  double crop_margin_mm = 30.0;      // fused meshes are cut to the truth's bounding box plus this
};

struct ViewerPayload {
  nlohmann::json data;               // {"panels": [...], "scalar_ranges", "scalar_labels", "default_colour_by"}
  std::vector<std::string> notes;    // decimations made (with the full-resolution PLY)
  std::vector<std::string> missing;  // parts that could not be shown, and why
  std::vector<std::pair<std::string, std::string>> full_meshes;  // panel title -> full-resolution PLY path
};

// scene may be null (no ROBI folder): no truth panel, no distances, no pose overlays.
ViewerPayload make_viewer_payload(const ReportScene& entry, const io::RobiScene* scene, const ViewerConfig& config);

}  // namespace binfuse::report
