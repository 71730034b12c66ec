#include "binfuse/fusion/observation.h"

#include <cmath>
#include <tuple>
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

namespace {

void require_rigid(const Pose& T_world_camera, const std::string& where) {
  require(is_rigid(T_world_camera.matrix()), "camera pose T_world_camera is not rigid (or not finite)", where,
          "give an orthonormal rotation with det +1, a finite translation in mm and last row 0 0 0 1");
}

Observation stereo_observation(const StereoFrame& frame, const StereoRig& rig, const stereo::InlierModel& model,
                               const ObservationConfig& config, const std::string& where) {
  rig.validate(where);
  require_rigid(frame.T_world_camera, where);
  Observation obs;
  obs.name = frame.name;
  obs.depth_mm = frame.depth_mm;
  obs.camera = rig.left;
  obs.T_world_camera = frame.T_world_camera;
  require(!obs.depth_mm.empty() && obs.depth_mm.cols == obs.camera.width && obs.depth_mm.rows == obs.camera.height,
          "depth map is " + std::to_string(obs.depth_mm.cols) + "x" + std::to_string(obs.depth_mm.rows) +
              " but the rig's left camera is " + std::to_string(obs.camera.width) + "x" +
              std::to_string(obs.camera.height),
          where, "use the rig the depth map was computed with");
  InlierMaps maps = inlier_maps_from_stereo(obs.depth_mm, frame.left, frame.right, rig, model, config.confidence, where);
  obs.confidence = std::move(maps.confidence);
  obs.inlier_probability = std::move(maps.inlier_probability);
  obs.sigma_mm = geometry::geometric_uncertainty(obs.depth_mm, obs.camera, config.geometry).sigma_mm;
  obs.validate(where);
  return obs;
}

}  // namespace

InlierMaps inlier_maps_from_stereo(const DepthImage& depth_mm, const GrayImage& left, const GrayImage& right,
                                   const StereoRig& rig, const stereo::InlierModel& model,
                                   const stereo::ConfidenceConfig& config, const std::string& where) {
  for (const auto& [image, side] : {std::pair{&left, "left"}, std::pair{&right, "right"}})
    require(image->size() == depth_mm.size(),
            std::string(side) + " pattern image is " + std::to_string(image->cols) + "x" +
                std::to_string(image->rows) + " but the depth map is " + std::to_string(depth_mm.cols) + "x" +
                std::to_string(depth_mm.rows),
            where, "give the rectified pattern pair the depth map was computed from");
  InlierMaps maps;
  const FloatImage shifts = stereo::shifts_from_depth(depth_mm, rig);
  const stereo::ShiftRange range = stereo::shift_range_of(shifts, config.shift_margin_px);
  maps.inlier_probability = FloatImage(depth_mm.size(), std::nanf(""));
  if (!range.empty()) {
    const stereo::ConfidenceMaps c = stereo::compute_confidence(left, right, shifts, range, config);
    maps.confidence = c.confidence;
    maps.inlier_probability = model.probability_map(c.confidence);
  }
  return maps;
}

Observation build_observation(const StereoFrame& frame, const StereoRig& rig, const stereo::InlierModel& model,
                              const ObservationConfig& config) {
  return stereo_observation(frame, rig, model, config, frame.name.empty() ? "stereo frame" : frame.name);
}

Observation build_observation(std::string name, DepthImage depth_mm, const Camera& camera, const Pose& T_world_camera,
                              FloatImage sigma_mm, FloatImage inlier_probability, const ObservationConfig& config) {
  const std::string where = name.empty() ? "observation" : name;
  camera.validate(where);
  require_rigid(T_world_camera, where);
  Observation obs;
  obs.name = std::move(name);
  obs.depth_mm = std::move(depth_mm);
  obs.camera = camera;
  obs.T_world_camera = T_world_camera;
  obs.inlier_probability = std::move(inlier_probability);
  // The size check comes first: the geometric sigma of a depth map of the wrong size is not computed.
  obs.validate(where);
  obs.sigma_mm = sigma_mm.empty() ? geometry::geometric_uncertainty(obs.depth_mm, obs.camera, config.geometry).sigma_mm
                                  : std::move(sigma_mm);
  obs.validate(where);
  return obs;
}

Observation build_observation(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                              const ObservationConfig& config) {
  require(view < scene.views.size(), "view index out of range", scene.scene_dir.string(), "check --views");
  const std::string where = scene.scene_dir.string() + " view " + scene.views[view].name;
  require(scene.views[view].has_pattern, "the view has no StereoPattern image pair", where,
          "the PSDF's confidence needs Ensenso/StereoPattern/{LEFT,RIGHT}_<view>.bmp; use --method tsdf otherwise");
  StereoFrame frame;
  frame.name = scene.views[view].name;
  frame.depth_mm = scene.load_depth(view);
  frame.T_world_camera = scene.views[view].T_world_camera;
  std::tie(frame.left, frame.right) = scene.load_pattern_pair(view);
  return stereo_observation(frame, scene.rig, model, config, where);
}

}  // namespace binfuse::fusion
