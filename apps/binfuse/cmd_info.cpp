// binfuse info: what a ROBI scene (real or simulated) or a frame manifest holds.
#include <fmt/format.h>

#include <iostream>

#include "binfuse/io/depth_range.h"
#include "binfuse/sim/realism_file.h"
#include "command.h"

namespace binfuse::cli {
namespace {

void print_range(const std::string& label, const io::DepthRange& r) {
  if (r.valid == 0) {
    std::cout << fmt::format("{:<14}no valid depth\n", label);
    return;
  }
  std::cout << fmt::format("{:<14}{:.1f} .. {:.1f} mm, {:.1f}% of pixels valid\n", label, r.min_mm, r.max_mm,
                           r.valid_percent());
}

void print_robi(const io::RobiScene& scene) {
  const Camera& c = scene.rig.left;
  std::cout << fmt::format("ROBI scene    {}\n", scene.scene_dir.string());
  std::cout << fmt::format("object        {}\n", scene.object_name);
  std::cout << fmt::format("views         {}\n", scene.views.size());
  std::cout << fmt::format("resolution    {}x{} (scale {})\n", c.width, c.height, c.scaling);
  std::cout << fmt::format("camera        fx {:.3f} fy {:.3f} cx_l {:.3f} cx_r {:.3f} cy {:.3f} baseline {:.4f} mm\n",
                           c.fx, c.fy, c.cx, scene.rig.right.cx, c.cy, scene.rig.baseline_mm);
  std::cout << fmt::format("camera files  {}\n", scene.rig_source);
  const io::RobiSceneSummary s = io::summarize_robi_scene(scene);
  std::cout << fmt::format("images        {} pattern pairs, {} projector-off pairs, {} GT_Depth_Raw\n", s.pattern_pairs,
                           s.stereo_pairs, s.gt_depth_views);
  print_range("raw depth", s.raw);
  if (s.gt_depth_views > 0) print_range("sprayed depth", s.sprayed);
  std::cout << fmt::format("objects       {}", scene.objects.size());
  const bool model = std::filesystem::exists(scene.object_model_path());
  std::cout << fmt::format(" (model {}{})\n", scene.object_model_path().string(), model ? "" : ", missing");
  for (const auto& [name, pose] : scene.objects) {
    const Eigen::Vector3d t = pose.translation();
    std::cout << fmt::format("  {:<12}at ({:.1f}, {:.1f}, {:.1f}) mm\n", name, t.x(), t.y(), t.z());
  }
  if (const auto realism = sim::read_realism_table(scene.scene_dir))
    std::cout << "simulator realism (Sim/realism.json):\n" << *realism;
}

void run_info(const std::string& input, const io::RobiReadOptions& options,
              const std::optional<std::filesystem::path>& data_root) {
  if (io::looks_like_robi_scene(input)) {
    print_robi(io::read_robi_scene(input, options));
    return;
  }
  const auto sequence = io::open_depth_sequence(input, options, data_root);
  const Camera& c = sequence->camera();
  std::cout << fmt::format("input         {}\n", sequence->description());
  std::cout << fmt::format("frames        {}\n", sequence->size());
  std::cout << fmt::format("resolution    {}x{}\n", c.width, c.height);
  std::cout << fmt::format("camera        fx {:.3f} fy {:.3f} cx {:.3f} cy {:.3f}\n", c.fx, c.fy, c.cx, c.cy);
  print_range("depth", io::depth_range(*sequence));
}

const RegisterCommand reg("info", [](CLI::App& app) {
  auto input = std::make_shared<std::string>();
  auto options = std::make_shared<io::RobiReadOptions>();
  auto data_root = std::make_shared<std::optional<std::filesystem::path>>();
  CLI::App* sub = app.add_subcommand("info", "print views, resolution, depth range and objects of a scene");
  sub->add_option("input", *input, "ROBI scene folder or frame manifest .json")->required();
  sub->add_option("--camera-dir", options->camera_dir, "folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml");
  sub->add_option("--data-root", *data_root, "root folder for a manifest's relative paths");
  sub->callback([input, options, data_root] { run_info(*input, *options, *data_root); });
});

}  // namespace
}  // namespace binfuse::cli
