// binfuse analytic-scene: writes the built-in analytic bin (spheres and boxes in an open bin) as a
// ROBI-layout scene with exact sprayed depth and noisy raw depth (io::write_analytic_scene).
#include <fmt/format.h>

#include <iostream>

#include "binfuse/io/analytic_scene_writer.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct AnalyticArgs {
  std::string out;
  io::AnalyticSceneConfig config;
};

void run(const AnalyticArgs& a) {
  const io::AnalyticSceneWritten w = io::write_analytic_scene(a.out, a.config);
  const io::AnalyticSceneConfig& c = a.config;
  std::cout << fmt::format("analytic bin: {} views at scale {} ({}x{}), noise {} mm at 450 mm, {:.1f}% outliers -> {}\n",
                           w.views, c.scale, w.rig.left.width, w.rig.left.height, c.noise_mm,
                           100.0 * c.outlier_fraction, w.scene_dir.string());
}

const RegisterCommand reg("analytic-scene", [](CLI::App& app) {
  auto a = std::make_shared<AnalyticArgs>();
  CLI::App* sub = app.add_subcommand("analytic-scene",
                                     "write the built-in analytic bin (spheres, boxes) as a ROBI scene with exact truth");
  sub->add_option("--out", a->out, "dataset root; the scene goes to <out>/Analytic/Scene_1")->required();
  sub->add_option("--views", a->config.views, "number of dome views")->capture_default_str();
  sub->add_option("--scale", a->config.scale, "image scale of the Ensenso rig (1, 0.5, 0.25)")->capture_default_str();
  sub->add_option("--noise-mm", a->config.noise_mm, "depth noise std at 450 mm (grows with z^2)")->capture_default_str();
  sub->add_option("--outlier-fraction", a->config.outlier_fraction, "share of pixels with a wrong depth")->capture_default_str();
  sub->add_option("--outlier-range-mm", a->config.outlier_range_mm, "outliers within +- this of the truth")->capture_default_str();
  sub->add_option("--distance-mm", a->config.distance_mm, "camera distance to the bin centre")->capture_default_str();
  sub->add_option("--seed", a->config.seed, "noise seed")->capture_default_str();
  sub->add_flag("--overwrite", a->config.overwrite, "replace an existing scene");
  sub->callback([a] { run(*a); });
});

}  // namespace
}  // namespace binfuse::cli
