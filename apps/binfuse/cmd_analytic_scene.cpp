// binfuse analytic-scene: writes the built-in analytic bin (spheres and boxes in an open bin,
// AnalyticScene::demo_bin) as a ROBI-layout scene with exact sprayed depth (GT_Depth_Raw) and
// noisy raw depth with outliers. It is the demo's data until the simulator is used instead, and a
// fixture with exact truth for the fusion tests.
#include <fmt/format.h>

#include <iostream>
#include <random>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/io/robi.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct AnalyticArgs {
  std::string out;
  int views = 12;
  double scale = 0.5;
  double noise_mm = 0.15;          // depth noise std at 450 mm; grows with z^2 as for stereo
  double outlier_fraction = 0.01;  // share of pixels replaced by a wrong depth
  double outlier_range_mm = 20.0;  // outliers lie uniformly within +- this of the true depth
  double distance_mm = 450.0;
  unsigned long long seed = 1;
  bool overwrite = false;
};

void run(const AnalyticArgs& a) {
  require(a.views >= 1, "need at least one view", "--views", "use for example 12");
  require(std::isfinite(a.scale) && a.scale > 0.0 && a.scale <= 1.0, "scale must be in (0, 1]", "--scale",
          "use 1, 0.5 or 0.25");
  require(std::isfinite(a.noise_mm) && a.noise_mm >= 0.0, "noise must be >= 0 mm", "--noise-mm", "use e.g. 0.15");
  require(a.outlier_fraction >= 0.0 && a.outlier_fraction <= 1.0, "outlier fraction must be in [0, 1]",
          "--outlier-fraction", "use e.g. 0.01");
  require(a.distance_mm > 100.0, "camera distance must exceed 100 mm", "--distance-mm", "the Ensenso works at 400-520");
  const StereoRig rig = StereoRig::ensenso_default().scaled(a.scale);
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const auto poses = dome_poses(a.views, {0, 0, 0}, a.distance_mm, 45.0);

  io::RobiWriter writer(a.out, "Analytic", 1, a.overwrite);
  writer.write_cameras(rig);
  std::map<std::string, Pose> objects;
  for (const auto& s : scene.shapes)
    if (s.id > 0) objects["Object_" + std::to_string(s.id)] = s.T_world_shape;
  writer.write_objects(objects);
  Pose right_offset = Pose::Identity();
  right_offset.translation() = Eigen::Vector3d(rig.baseline_mm, 0, 0);
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string name = "view_" + std::to_string(i);
    const DepthImage exact = scene.render_depth(rig.left, poses[i]);
    DepthImage raw = exact.clone();
    std::mt19937_64 rng(a.seed * 7919ULL + i);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (int v = 0; v < raw.rows; ++v)
      for (int u = 0; u < raw.cols; ++u) {
        float& z = raw(v, u);
        if (z <= 0.0f) continue;
        const double zz = z;
        if (uniform(rng) < a.outlier_fraction) {
          z = static_cast<float>(zz + (2.0 * uniform(rng) - 1.0) * a.outlier_range_mm);
        } else {
          const double std_mm = a.noise_mm * (zz / 450.0) * (zz / 450.0);
          z = static_cast<float>(zz + std_mm * gauss(rng));
        }
      }
    writer.write_view(name, poses[i], poses[i] * right_offset, raw, {}, {}, {}, {});
    writer.write_gt_depth(name, poses[i], exact);
  }
  writer.finish();
  std::cout << fmt::format("analytic bin: {} views at scale {} ({}x{}), noise {} mm at 450 mm, {:.1f}% outliers -> {}\n",
                           poses.size(), a.scale, rig.left.width, rig.left.height, a.noise_mm,
                           100.0 * a.outlier_fraction, writer.scene_dir().string());
}

const RegisterCommand reg("analytic-scene", [](CLI::App& app) {
  auto a = std::make_shared<AnalyticArgs>();
  CLI::App* sub = app.add_subcommand("analytic-scene",
                                     "write the built-in analytic bin (spheres, boxes) as a ROBI scene with exact truth");
  sub->add_option("--out", a->out, "dataset root; the scene goes to <out>/Analytic/Scene_1")->required();
  sub->add_option("--views", a->views, "number of dome views")->capture_default_str();
  sub->add_option("--scale", a->scale, "image scale of the Ensenso rig (1, 0.5, 0.25)")->capture_default_str();
  sub->add_option("--noise-mm", a->noise_mm, "depth noise std at 450 mm (grows with z^2)")->capture_default_str();
  sub->add_option("--outlier-fraction", a->outlier_fraction, "share of pixels with a wrong depth")->capture_default_str();
  sub->add_option("--outlier-range-mm", a->outlier_range_mm, "outliers within +- this of the truth")->capture_default_str();
  sub->add_option("--distance-mm", a->distance_mm, "camera distance to the bin centre")->capture_default_str();
  sub->add_option("--seed", a->seed, "noise seed")->capture_default_str();
  sub->add_flag("--overwrite", a->overwrite, "replace an existing scene");
  sub->callback([a] { run(*a); });
});

}  // namespace
}  // namespace binfuse::cli
