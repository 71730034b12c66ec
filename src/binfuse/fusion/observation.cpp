#include "binfuse/fusion/observation.h"

#include <cmath>
#include <utility>

#include "binfuse/core/error.h"

namespace binfuse::fusion {

void Observation::validate(const std::string& where) const {
  require(!depth_mm.empty(), "the observation has no depth image", where, "load the view's depth first");
  require(depth_mm.cols == camera.width && depth_mm.rows == camera.height,
          "depth image size differs from the camera", where, "use the camera of this view");
  auto same_size = [&](const FloatImage& m, const std::string& what) {
    require(m.empty() || m.size() == depth_mm.size(),
            what + " map is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " but the depth is " +
                std::to_string(depth_mm.cols) + "x" + std::to_string(depth_mm.rows),
            where, "compute the " + what + " map from this view's depth image");
  };
  same_size(sigma_mm, "sigma");
  same_size(inlier_probability, "inlier probability");
  same_size(confidence, "confidence");
  // The per-pixel checks cost nothing when they pass: the scan only looks for the first bad pixel,
  // and the message is built for that one pixel (formatting one per pixel cost 0.3 s per view).
  auto first_bad = [](const FloatImage& m, auto bad) -> std::pair<int, int> {
    for (int v = 0; v < m.rows; ++v) {
      const float* row = m.ptr<float>(v);
      bool any = false;
      for (int u = 0; u < m.cols; ++u) any |= bad(row[u]);
      if (any)
        for (int u = 0; u < m.cols; ++u)
          if (bad(row[u])) return {u, v};
    }
    return {-1, -1};
  };
  // NaN passes (no probability there); any other value outside [0, 1] is refused.
  const auto [pu, pv] = first_bad(inlier_probability, [](float p) { return p < 0.0f || p > 1.0f; });
  if (pu >= 0)
    throw Error("inlier probability " + std::to_string(inlier_probability(pv, pu)) + " at pixel (" +
                    std::to_string(pu) + ", " + std::to_string(pv) + ") is outside [0, 1]",
                where, "pi must be a probability (NaN marks pixels without one)");
  const auto [su, sv] = first_bad(sigma_mm, [](float s) { return s < 0.0f; });
  if (su >= 0)
    throw Error("negative sigma at pixel (" + std::to_string(su) + ", " + std::to_string(sv) + ")", where,
                "sigma is a standard deviation in mm (0 or NaN marks pixels without one)");
}

Observation build_observation(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                              const ObservationConfig& config) {
  require(view < scene.views.size(), "view index out of range", scene.scene_dir.string(), "check --views");
  const std::string where = scene.scene_dir.string() + " view " + scene.views[view].name;
  require(scene.views[view].has_pattern, "the view has no StereoPattern image pair", where,
          "the PSDF's confidence needs Ensenso/StereoPattern/{LEFT,RIGHT}_<view>.bmp; use --method tsdf otherwise");
  Observation obs;
  obs.name = scene.views[view].name;
  obs.depth_mm = scene.load_depth(view);
  obs.camera = scene.rig.left;
  obs.T_world_camera = scene.views[view].T_world_camera;

  const auto [left, right] = scene.load_pattern_pair(view);
  const FloatImage shifts = stereo::shifts_from_depth(obs.depth_mm, scene.rig);
  const stereo::ShiftRange range = stereo::shift_range_of(shifts, config.confidence.shift_margin_px);
  obs.inlier_probability = FloatImage(obs.depth_mm.size(), std::nanf(""));
  if (!range.empty()) {
    const stereo::ConfidenceMaps maps = stereo::compute_confidence(left, right, shifts, range, config.confidence);
    obs.confidence = maps.confidence;
    obs.inlier_probability = model.probability_map(maps.confidence);
  }
  obs.sigma_mm = geometry::geometric_uncertainty(obs.depth_mm, obs.camera, config.geometry).sigma_mm;
  obs.validate(where);
  return obs;
}

}  // namespace binfuse::fusion
