// What `binfuse report` finds in a results folder. Two layouts are read, and any mix of their parts:
//   the demo's (scripts/demo.sh):   data/<Object>/Scene_<n>/ (one ROBI scene), <method>.ply,
//                                   eval.json, detect/poses/<Object>_<Scene>_<input>.json
//   bench-recon's work folder:      data/<Object>/Scene_<n>/, fused/<Object>/<Scene>/<method>.ply,
//                                   results/<Object>_<Scene>.json, detect/table2.json,
//                                   detect/poses/<Object>_<Scene>_<input>.json
//   the docs folder (make bench):  results.json (bench-recon's tables), bench/<bench>.json (Google
//                                   Benchmark output of scripts/bench.sh)
// Nothing is required: what is absent goes to `missing`, in words a user can act on.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace binfuse::report {

struct ReportScene {
  std::string object, scene;                              // "Gear", "Scene_1"
  std::filesystem::path scene_dir;                        // the ROBI scene (empty when absent)
  std::map<std::string, std::filesystem::path> meshes;    // method ("tsdf", "psdf", ...) -> PLY
  nlohmann::json evaluation;                              // eval JSON of the scene, or null
  std::map<std::string, std::filesystem::path> poses;     // input ("psdf", "gt-mesh", ...) -> poses JSON
  bool data_only = false;  // a ROBI scene without any result while other scenes have some: left out
  std::string key() const { return object + "/" + scene; }
};

struct ReportInputs {
  std::filesystem::path root;
  std::vector<ReportScene> scenes;  // sorted by object, then scene number
  nlohmann::json detection;         // bench-detect's JSON (table2, ...), or null
  nlohmann::json results;           // bench-recon's merged results.json (table1, convergence, detection), or null
  std::vector<std::pair<std::string, nlohmann::json>> benchmarks;  // bench/<name>.json (Google Benchmark), by name
  std::vector<std::string> missing;
};

// Throws binfuse::Error when root is not a folder.
ReportInputs discover_report_inputs(const std::filesystem::path& root);

// The view of the pictures (ReportConfig::view) against the scenes that can have pictures (a ROBI
// scene folder, not data_only): throws binfuse::Error naming "view" and the most views a scene has
// when no readable scene has that view, so that the report would have no picture at all (F11). A
// view that only some scenes lack is left to the report, which lists those scenes as missing.
// Nothing is checked when figure_scenes is 0 or no scene can be read (the report lists why).
void check_picture_view(const ReportInputs& inputs, int view, size_t figure_scenes);

}  // namespace binfuse::report
