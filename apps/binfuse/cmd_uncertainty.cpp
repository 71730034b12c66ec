// binfuse uncertainty: geometric uncertainty sigma_p (SPEC §5) of every view (or the chosen views)
// of a ROBI scene. Writes per view SIGMA_<view>.tiff (float32, mm, 0 = no estimate) and
// SIGMA_<view>.png (colour-mapped: turbo from 0 to --png-max-mm, black = no estimate), and
// uncertainty_report.json with the counts of each view.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/geometry/scene_uncertainty.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/image_files.h"
#include "binfuse/io/robi.h"
#include "binfuse/io/view_selection.h"
#include "binfuse/report/report_figures.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct UncertaintyArgs {
  std::string scene, views = "all", out, form = "centered", direction = "normal";
  io::RobiReadOptions robi;
  double png_max_mm = 1.0;
  int threads = 0;
  geometry::GeometricUncertaintyConfig config;
};

void run(UncertaintyArgs& a) {
  a.config.form = geometry::sigma_form_from_string(a.form, "--form");
  a.config.direction = geometry::sigma_direction_from_string(a.direction, "--direction");
  a.config.validate("GeometricUncertaintyConfig");  // the image size is checked by scene_uncertainty
  require(a.png_max_mm > 0.0, "the colour scale's top must be positive", "--png-max-mm", "use e.g. 1.0");
  const io::RobiScene scene = io::read_robi_scene(a.scene, a.robi);
  const std::vector<size_t> selected = io::select_views(a.views, scene, "--views " + a.views);
  ThreadLimit threads(a.threads);
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  const auto write_view = [&](const geometry::ViewUncertainty& v, const geometry::GeometricUncertaintyResult& r) {
    io::write_float_tiff(out / ("SIGMA_" + v.name + ".tiff"), r.sigma_mm);
    io::write_png(out / ("SIGMA_" + v.name + ".png"),
                  report::turbo_image(r.sigma_mm, 0.0, a.png_max_mm, cv::Mat_<uint8_t>(r.sigma_mm > 0.0f)));
    std::cout << fmt::format("{}: sigma for {} of {} points (median {:.3f} mm; {} too few neighbours, {} degenerate, "
                             "{} window-limited{}) -> SIGMA_{}.tiff/.png\n",
                             v.name, v.stats.estimated, v.stats.points, v.median_sigma_mm, v.stats.too_few_neighbours,
                             v.stats.degenerate + v.stats.ill_conditioned, v.stats.window_limited,
                             a.config.form == geometry::SigmaForm::paper
                                 ? fmt::format(", {} negative clamped", v.stats.negative_clamped)
                                 : std::string(),
                             v.name);
    // A neighbour count that most points cannot reach (F11): a few sigma-less points are normal at
    // holes and borders; half of them or more is the count, not the scene.
    if (v.stats.too_few_neighbours > 0 && 2 * v.stats.too_few_neighbours >= v.stats.points)
      spdlog::warn("{}: --neighbours {}: only {} of {} points got a sigma; {} had fewer than {} valid points within the "
                   "largest window (use fewer --neighbours (the default is 24) or a larger --max-window-radius-px)",
                   v.name, a.config.neighbours, v.stats.estimated, v.stats.points, v.stats.too_few_neighbours,
                   a.config.neighbours);
  };
  nlohmann::json report = geometry::to_json(geometry::scene_uncertainty(scene, selected, a.config, write_view), a.config);
  report["png_max_mm"] = a.png_max_mm;
  io::write_bytes_atomically(out / "uncertainty_report.json", report.dump(2) + "\n");
}

const RegisterCommand reg("uncertainty", [](CLI::App& app) {
  auto a = std::make_shared<UncertaintyArgs>();
  CLI::App* sub = app.add_subcommand(
      "uncertainty", "geometric uncertainty sigma_p (local quadric fits, SPEC §5) of a ROBI scene's depth maps");
  sub->add_option("scene", a->scene, "ROBI scene folder (.../<Object>/Scene_<n>)")->required();
  sub->add_option("--view,--views", a->views,
                  "views: all, a count N, or indices/ranges/names (\"0,3,10-19,view_42\")")
      ->capture_default_str();
  sub->add_option("--out", a->out, "output folder for SIGMA_<view>.tiff/.png and uncertainty_report.json")->required();
  sub->add_option("--neighbours", a->config.neighbours, "N nearest neighbours in 3D, the point included (>= 7)")
      ->capture_default_str();
  sub->add_option("--form", a->form, "centered: mean (eps_i - eps_p)^2; paper: eq. 14 as printed, clamped at 0")
      ->capture_default_str();
  sub->add_option("--direction", a->direction,
                  "normal: sigma along the surface normal (SPEC §5); depth: along the camera z axis (the SDF's)")
      ->capture_default_str();
  sub->add_option("--sigma-min-mm", a->config.sigma_min_mm, "floor of sigma, mm")->capture_default_str();
  sub->add_option("--max-window-radius-px", a->config.max_window_radius_px,
                  "largest image window of the kNN search (half-size, pixels)")
      ->capture_default_str();
  sub->add_option("--png-max-mm", a->png_max_mm, "sigma at the top of the PNG colour scale, mm")->capture_default_str();
  sub->add_option("--camera-dir", a->robi.camera_dir, "camera folder when <root>/cam has none");
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run(*a); });
}, {{"GeometricUncertaintyConfig.neighbours", "--neighbours"},
    {"GeometricUncertaintyConfig.sigma_min_mm", "--sigma-min-mm"},
    {"GeometricUncertaintyConfig.initial_radius_px / max_radius_px", "--max-window-radius-px"}});

}  // namespace
}  // namespace binfuse::cli
