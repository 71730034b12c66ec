#include "binfuse/eval/match_model_training.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "binfuse/core/error.h"
#include "binfuse/eval/sensor_visibility.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/sim_scene_file.h"
#include "binfuse/sim/sim_writer.h"

namespace binfuse::eval {

void MatchTrainingConfig::validate() const {
  require(pixel_stride >= 1 && pixel_stride <= 64, "the pixel stride must be 1..64", "pixel_stride", "use e.g. 4");
  require(view_stride >= 1, "the view stride must be >= 1", "view_stride", "use 1 for every view");
  require(std::isfinite(max_depth_step_mm) && max_depth_step_mm > 0.0, "max_depth_step_mm must be > 0",
          "max_depth_step_mm", "use e.g. 2");
}

MatchTrainingStats add_scene_to_match_model(const io::RobiScene& scene, const MatchTrainingConfig& config,
                                            nbv::MatchModel& model) {
  config.validate();
  require(is_simulated_scene(scene), "the match model is learned against exact truth, which this scene lacks",
          scene.scene_dir.string(), "train on scenes written by binfuse simulate");
  const nlohmann::json sim = io::read_json_file(io::sim_scene_file(scene.scene_dir));
  std::vector<int32_t> labels;
  const OcclusionScene occluders(simulated_scene_mesh(scene, labels));
  const SensorPoses eyes = sensor_poses(scene, sim);
  const Camera& cam = scene.rig.left;
  const int s = config.pixel_stride;
  const auto step = static_cast<float>(config.max_depth_step_mm);
  MatchTrainingStats stats;
  for (size_t v = 0; v < scene.views.size(); v += static_cast<size_t>(config.view_stride)) {
    const io::RobiView& view = scene.views[v];
    const DepthImage exact = sim::read_sim_exact_depth(scene.scene_dir, view.name, scene.rig.depth_unit_mm);
    const DepthImage raw = scene.load_depth(v);
    const LabelImage mask = config.objects_only ? sim::read_sim_mask(scene.scene_dir, view.name) : LabelImage();
    require(exact.cols == cam.width && exact.rows == cam.height, "Sim/Exact_Depth of " + view.name + " is not the camera's size",
            scene.scene_dir.string(), "regenerate the scene with binfuse simulate");
    ++stats.views;
    std::vector<Eigen::Vector3f> points, normals;
    std::vector<uint8_t> good;
    const Pose& T = view.T_world_camera;
    for (int y = s / 2; y + 1 < exact.rows; y += s)
      for (int x = s / 2; x + 1 < exact.cols; x += s) {
        if (x < 1 || y < 1) continue;
        if (config.objects_only && mask(y, x) <= 0) continue;
        const float z = exact(y, x), zl = exact(y, x - 1), zr = exact(y, x + 1), zu = exact(y - 1, x), zd = exact(y + 1, x);
        if (!is_valid_depth(z) || !is_valid_depth(zl) || !is_valid_depth(zr) || !is_valid_depth(zu) || !is_valid_depth(zd))
          continue;
        if (std::abs(zr - zl) > 2.0f * step || std::abs(zd - zu) > 2.0f * step) continue;
        const Eigen::Vector3d du = cam.backproject(x + 1, y, zr) - cam.backproject(x - 1, y, zl);
        const Eigen::Vector3d dv = cam.backproject(x, y + 1, zd) - cam.backproject(x, y - 1, zu);
        const Eigen::Vector3d n = T.linear() * du.cross(dv);
        if (!(n.squaredNorm() > 0.0)) continue;
        points.push_back((T * cam.backproject(x, y, z)).cast<float>());
        normals.push_back(n.normalized().cast<float>());
        const float r = raw(y, x);
        good.push_back(is_valid_depth(r) && std::abs(r - z) <= model.config().good_tolerance_mm ? 1 : 0);
      }
    stats.pixels += points.size();
    std::vector<uint8_t> keep(points.size(), 1);
    const Pose T_right = T * eyes.T_left_right.at(v);
    const Pose T_projector = T * eyes.T_left_projector;
    keep_seen_by_eye(occluders, points, normals, T.translation(), Eye{T_right, &scene.rig.right}, {}, keep);
    keep_seen_by_eye(occluders, points, normals, T.translation(), Eye{T_projector, nullptr}, {}, keep);
    for (size_t i = 0; i < points.size(); ++i) {
      if (!keep[i]) continue;
      ++stats.visible;
      stats.good += good[i];
      model.add(nbv::match_geometry(points[i].cast<double>(), normals[i].cast<double>(), T.translation(),
                                    T_right.translation(), T_projector.translation()),
                good[i] != 0);
    }
  }
  return stats;
}

MatchTraining train_match_model(const std::vector<std::filesystem::path>& scenes, const MatchTrainingConfig& config,
                                const nbv::MatchModelConfig& model_config) {
  config.validate();
  require(!scenes.empty(), "no scene to learn from", "scenes", "give simulated ROBI scene folders (the train split)");
  MatchTraining t{nbv::MatchModel(model_config), {}};
  std::string names;
  for (const auto& dir : scenes) {
    const io::RobiScene scene = io::read_robi_scene(dir);
    const MatchTrainingStats s = add_scene_to_match_model(scene, config, t.model);
    t.stats.views += s.views;
    t.stats.pixels += s.pixels;
    t.stats.visible += s.visible;
    t.stats.good += s.good;
    names += (names.empty() ? "" : ", ") + scene.object_name + "/" + scene.scene_dir.filename().string();
  }
  require(t.stats.visible > 0, "no pixel of these scenes is visible to the left and right cameras and the projector",
          "scenes", "check that the scenes have Sim/Exact_Depth and their views see the bin");
  t.model.trained_on = std::to_string(t.stats.views) + " views of " + names + " (" +
                       (config.objects_only ? "the parts' pixels, " : "") + "every " +
                       std::to_string(config.pixel_stride) + "th pixel, every " + std::to_string(config.view_stride) +
                       "th view; " + std::to_string(t.stats.visible) + " points seen by all three eyes, good = raw depth within " +
                       fmt::format("{:g}", model_config.good_tolerance_mm) + " mm of the exact depth)";
  return t;
}

}  // namespace binfuse::eval
