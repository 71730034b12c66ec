// binfuse info: what a ROBI scene (real or simulated) or a frame manifest holds.
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/robi.h"
#include "binfuse/sim/realism.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct DepthRange {
  double min = std::numeric_limits<double>::infinity();
  double max = 0.0;
  size_t valid = 0, total = 0;
};

void accumulate(const DepthImage& depth, DepthRange& range) {
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth(v, u);
      ++range.total;
      if (!is_valid_depth(z)) continue;
      ++range.valid;
      range.min = std::min(range.min, double(z));
      range.max = std::max(range.max, double(z));
    }
}

void print_range(const std::string& label, const DepthRange& r) {
  if (r.valid == 0) {
    std::cout << fmt::format("{:<14}no valid depth\n", label);
    return;
  }
  std::cout << fmt::format("{:<14}{:.1f} .. {:.1f} mm, {:.1f}% of pixels valid\n", label, r.min, r.max,
                           100.0 * double(r.valid) / double(r.total));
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
  size_t pattern = 0, stereo = 0, gt = 0;
  DepthRange raw, sprayed;
  for (size_t i = 0; i < scene.views.size(); ++i) {
    pattern += scene.views[i].has_pattern;
    stereo += scene.views[i].has_stereo;
    gt += scene.views[i].has_gt_depth;
    accumulate(scene.load_depth(i), raw);
    if (scene.views[i].has_gt_depth) accumulate(scene.load_gt_depth(i), sprayed);
  }
  std::cout << fmt::format("images        {} pattern pairs, {} projector-off pairs, {} GT_Depth_Raw\n", pattern,
                           stereo, gt);
  print_range("raw depth", raw);
  if (gt > 0) print_range("sprayed depth", sprayed);
  std::cout << fmt::format("objects       {}", scene.objects.size());
  const bool model = std::filesystem::exists(scene.object_model_path());
  std::cout << fmt::format(" (model {}{})\n", scene.object_model_path().string(), model ? "" : ", missing");
  for (const auto& [name, pose] : scene.objects) {
    const Eigen::Vector3d t = pose.translation();
    std::cout << fmt::format("  {:<12}at ({:.1f}, {:.1f}, {:.1f}) mm\n", name, t.x(), t.y(), t.z());
  }
  const auto realism = scene.scene_dir / "Sim" / "realism.json";
  if (std::filesystem::exists(realism)) {
    std::ifstream in(realism);
    try {
      const auto j = nlohmann::json::parse(in);
      std::cout << "simulator realism (Sim/realism.json):\n" << sim::format_realism(j);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("invalid JSON: ") + e.what(), realism.string(), "re-run binfuse simulate");
    }
  }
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
  DepthRange range;
  for (size_t i = 0; i < sequence->size(); ++i) accumulate(sequence->load(i).depth_mm, range);
  print_range("depth", range);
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
