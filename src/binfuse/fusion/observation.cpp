#include "binfuse/fusion/observation.h"

#include <cmath>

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
  for (int v = 0; v < inlier_probability.rows; ++v)
    for (int u = 0; u < inlier_probability.cols; ++u) {
      const float p = inlier_probability(v, u);
      require(std::isnan(p) || (p >= 0.0f && p <= 1.0f),
              "inlier probability " + std::to_string(p) + " at pixel (" + std::to_string(u) + ", " +
                  std::to_string(v) + ") is outside [0, 1]",
              where, "pi must be a probability (NaN marks pixels without one)");
    }
  for (int v = 0; v < sigma_mm.rows; ++v)
    for (int u = 0; u < sigma_mm.cols; ++u)
      require(!(sigma_mm(v, u) < 0.0f), "negative sigma at pixel (" + std::to_string(u) + ", " + std::to_string(v) + ")",
              where, "sigma is a standard deviation in mm (0 or NaN marks pixels without one)");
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
