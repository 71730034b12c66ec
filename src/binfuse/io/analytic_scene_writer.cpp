#include "binfuse/io/analytic_scene_writer.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <random>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/io/robi.h"

namespace binfuse::io {

void AnalyticSceneConfig::validate() const {
  require(views >= 1, "need at least one view", "views", "use for example 12");
  require(std::isfinite(scale) && scale > 0.0 && scale <= 1.0, "scale must be in (0, 1]", "scale", "use 1, 0.5 or 0.25");
  require(std::isfinite(noise_mm) && noise_mm >= 0.0, "noise must be >= 0 mm", "noise_mm", "use e.g. 0.15");
  require(outlier_fraction >= 0.0 && outlier_fraction <= 1.0, "outlier fraction must be in [0, 1]", "outlier_fraction",
          "use e.g. 0.01");
  // A negative range was taken as its absolute value, silently (F11).
  require(std::isfinite(outlier_range_mm) && outlier_range_mm >= 0.0,
          "the outlier range must be a number of mm >= 0 (it is " + fmt::format("{}", outlier_range_mm) + ")",
          "outlier_range_mm", "outliers lie uniformly within +- this of the true depth; use e.g. 20");
  require(distance_mm > 100.0, "camera distance must exceed 100 mm", "distance_mm", "the Ensenso works at 400-520");
}

DepthImage analytic_raw_depth(const DepthImage& exact_mm, const AnalyticSceneConfig& c, size_t view) {
  DepthImage raw = exact_mm.clone();
  std::mt19937_64 rng(c.seed * 7919ULL + view);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u) {
      float& z = raw(v, u);
      if (z <= 0.0f) continue;
      const double zz = z;
      if (uniform(rng) < c.outlier_fraction) {
        z = static_cast<float>(zz + (2.0 * uniform(rng) - 1.0) * c.outlier_range_mm);
      } else {
        const double std_mm = c.noise_mm * (zz / 450.0) * (zz / 450.0);
        z = static_cast<float>(zz + std_mm * gauss(rng));
      }
    }
  return raw;
}

AnalyticSceneWritten write_analytic_scene(const std::filesystem::path& dataset_root, const AnalyticSceneConfig& c) {
  c.validate();
  const StereoRig rig = StereoRig::ensenso_default().scaled(c.scale);
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const auto poses = dome_poses(c.views, {0, 0, 0}, c.distance_mm, 45.0);
  RobiWriter writer(dataset_root, "Analytic", 1, c.overwrite);
  writer.write_cameras(rig);
  std::map<std::string, Pose> objects;
  for (const auto& s : scene.shapes)
    if (s.id > 0) objects[object_name(s.id)] = s.T_world_shape;
  writer.write_objects(objects);
  Pose right_offset = Pose::Identity();
  right_offset.translation() = Eigen::Vector3d(rig.baseline_mm, 0, 0);
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string name = "view_" + std::to_string(i);
    const DepthImage exact = scene.render_depth(rig.left, poses[i]);
    writer.write_view(name, poses[i], poses[i] * right_offset, analytic_raw_depth(exact, c, i), {}, {}, {}, {});
    writer.write_gt_depth(name, poses[i], exact);
  }
  writer.finish();
  return {writer.scene_dir(), rig, poses.size()};
}

}  // namespace binfuse::io
