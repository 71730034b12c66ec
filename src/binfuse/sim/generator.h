// The scene generator (SPEC §11, issue 3): part -> Bullet pile -> dome views -> rendered pattern
// and projector-off pairs -> SGBM raw depth and sprayed GT depth -> the ROBI layout
// (<out>/<Object>/Scene_<n>/..., cam/, Object_models/) via io::RobiWriter, plus the Sim/ extras
// (sim_writer.h) and the realism report. `binfuse simulate` is a thin shell around this.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "binfuse/sim/dome.h"
#include "binfuse/sim/matcher.h"
#include "binfuse/sim/pile.h"
#include "binfuse/sim/realism.h"
#include "binfuse/sim/renderer.h"

namespace binfuse::sim {

struct SimulationConfig {
  std::filesystem::path out_dir;       // dataset root
  std::string object = "Gear";         // a procedural part (part_names()) ...
  std::filesystem::path model_file;    // ... or a CAD model (then `object` is ignored)
  std::string material;                // material of a CAD model (default "zinc"); for a
                                       // procedural part: replaces its materials when set
  std::string bin = "full";            // full | low
  int scenes = 1;                      // Scene_<first_scene> ...
  int first_scene = 1;
  int views = 0;                       // 0 = the whole dome (88 full / 42 low)
  double scale = 1.0;                  // image scale (1, 0.5, 0.25): intrinsics scaled
  uint64_t seed = 0;
  bool overwrite = false;              // replace existing scenes
  bool pose_noise = false;             // calibration noise on the recorded poses (DomeConfig)
  int num_parts = 0;                   // 0 = the part's default count for the bin type; at most
                                       // max_num_parts(part) (pile.h)
  bool previews = false;               // write Sim/Preview/PREVIEW_<view>.png (write_preview)
  RenderConfig render;
  MatcherConfig matcher;
  void validate() const;
};

struct SceneSummary {
  int scene = 0;
  std::filesystem::path scene_dir;
  int objects = 0;
  int views = 0;
  bool at_rest = false;
  double seconds = 0.0;
  nlohmann::json realism;
};

// Progress: (done views, total views of the run, message).
using Progress = std::function<void(int, int, const std::string&)>;

// Builds the part of the configuration (procedural or CAD). Throws binfuse::Error for an
// unknown name or an unreadable model.
PartModel make_configured_part(const SimulationConfig& config);

// Simulates config.scenes scenes and returns one summary per scene.
std::vector<SceneSummary> simulate(const SimulationConfig& config, const Progress& progress = {});

}  // namespace binfuse::sim
