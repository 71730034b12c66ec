// binfuse simulate: the digital twin of the ROBI capture (SPEC §11, issue 3). Drops parts into a
// bin, renders the Ensenso-like active stereo views, matches raw depth and writes the ROBI layout
// with Sim/ extras; prints a per-scene summary with the realism figures.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <climits>
#include <iostream>
#include <memory>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/io/view_selection.h"
#include "binfuse/sim/dome.h"
#include "binfuse/sim/generator.h"
#include "command.h"
#include "progress.h"

namespace binfuse::cli {
namespace {

struct SimulateArgs {
  sim::SimulationConfig config;
  std::string views = "all";
  int threads = 0;
};

void run(SimulateArgs a) {
  // More views than the dome has are all of them (sim::select_views).
  a.config.views = static_cast<int>(std::min<size_t>(io::parse_view_count(a.views, "--views"), INT_MAX));
  // More views than the dome has: say so instead of writing fewer silently (docs/reliability.md, F11).
  if (a.config.bin == "full" || a.config.bin == "low") {
    const int dome_views = (a.config.bin == "full" ? sim::DomeConfig::full_bin() : sim::DomeConfig::low_bin()).num_views;
    if (a.config.views > dome_views)
      spdlog::warn("--views {}: the dome of a {} bin has {} views; all {} are simulated", a.views, a.config.bin,
                   dome_views, dome_views);
  }
  const ThreadLimit limit(a.threads);
  std::unique_ptr<Progress> bar;
  const auto summaries = sim::simulate(a.config, [&](int done, int total, const std::string& what) {
    if (!bar) bar = std::make_unique<Progress>("simulate", static_cast<size_t>(total));
    if (what == "done") bar->done();
    else if (done > 0) bar->step(what);
  });
  for (const auto& s : summaries) {
    std::cout << fmt::format("Scene_{}: {} parts{}, {} views, {:.1f} s -> {}\n", s.scene, s.objects,
                             s.at_rest ? "" : " (pile not fully at rest)", s.views, s.seconds,
                             s.scene_dir.string());
    std::cout << sim::format_realism(s.realism);
  }
}

const RegisterCommand reg("simulate", [](CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto& c = a->config;
  CLI::App* sub = app.add_subcommand(
      "simulate", "simulate ROBI-like bin scenes (active stereo digital twin) in the ROBI layout");
  sub->add_option("--out", c.out_dir, "dataset root; scenes go to <out>/<Object>/Scene_<n>")->required();
  sub->add_option("--object", c.object,
                  "procedural part: Zigzag, Chrome_screw, Gear, Eye_bolt, Tube_fitting, "
                  "DIN_connector, DSub_connector")->capture_default_str();
  sub->add_option("--model", c.model_file, "a CAD model (STL, OBJ, PLY in mm) instead of --object");
  sub->add_option("--material", c.material,
                  "material of --model (default zinc) or override for --object: matte, sprayed, "
                  "black_plastic, sheet_steel, zinc, brass, nickel, polished_steel, chrome");
  sub->add_option("--bin", c.bin, "full (stacked pile, 88 views) or low (few parts, 42 views)")->capture_default_str();
  sub->add_option("--scenes", c.scenes, "number of scenes")->capture_default_str();
  sub->add_option("--first-scene", c.first_scene, "number of the first scene folder")->capture_default_str();
  sub->add_option("--views", a->views, "all, or N views spread over the dome sweep")->capture_default_str();
  sub->add_option("--scale", c.scale, "image scale (1 = 1280x1024, 0.5, 0.25)")->capture_default_str();
  sub->add_option("--seed", c.seed, "seed of piles, pose noise and sensor noise")->capture_default_str();
  sub->add_option("--parts", c.num_parts, "parts per bin (0 = the part's default)")->capture_default_str();
  sub->add_flag("--pose-noise", c.pose_noise, "calibration noise on the recorded poses (0.15 mm, 0.02 deg)");
  sub->add_flag("--overwrite", c.overwrite, "replace existing scenes");
  sub->add_flag("--previews", c.previews, "also write Sim/Preview/PREVIEW_<view>.png (left | raw depth | error)");
  sub->add_option("--matcher", c.matcher.mode, "SGBM mode: sgbm, hh or 3way")->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all cores)")->capture_default_str();
  sub->callback([a] { run(*a); });
}, {{"out_dir", "--out"}, {"num_parts", "--parts"}, {"matcher mode", "--matcher"}});

}  // namespace
}  // namespace binfuse::cli
