#include "binfuse/bench/recon_work_folder.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/task_claim.h"

namespace binfuse::bench {

nlohmann::json work_configuration(const ReconBenchmarkConfig& c) {
  nlohmann::json j = {{"preset", c.preset},
                      {"scale", c.image_scale},
                      {"voxel_size_mm", c.fusion.grid.voxel_size_mm},
                      {"truncation_mm", c.fusion.integration.truncation_mm},
                      {"sdf_distance", fusion::to_string(c.fusion.integration.distance)},
                      {"parts", c.parts},
                      {"full_bins", c.full_bins},
                      {"low_bins", c.low_bins},
                      {"train_per_bin", c.train_per_bin},
                      {"views", c.views_per_scene},
                      {"seed", c.seed}};
  // The PSDF's tau floor changes every PSDF result of the train and test phases. Recorded only when
  // set, so that the folders of runs without it (every run before the flag) still resume.
  if (c.fusion.psdf.min_tau_mm != 0.0) j["min_tau_mm"] = c.fusion.psdf.min_tau_mm;
  return j;
}

void check_work_folder(const ReconBenchmarkConfig& c) {
  const std::filesystem::path path = c.work_dir / "bench.json";
  const nlohmann::json mine = work_configuration(c);
  // A work folder that is a file, or lies under one, is named as such (F7), not as its claims/ folder.
  io::create_output_folder(c.work_dir, "the work folder");
  // Under a claim: of two processes starting at once on a new folder, one records and the other
  // compares.
  const io::TaskClaim claim = io::TaskClaim::wait_for(c.work_dir / "claims", "bench-json");
  if (!std::filesystem::exists(path)) {
    io::write_json_file(path, mine, 2);
    return;
  }
  const nlohmann::json theirs = io::read_json_file(path);
  std::vector<std::string> differ;
  // The preset only fills defaults: what it set is compared field by field.
  for (const auto& [key, value] : mine.items())
    if (key != "preset" && (!theirs.contains(key) || theirs[key] != value))
      differ.push_back(fmt::format("{} {} (this run: {})", key, theirs.contains(key) ? theirs[key].dump() : "unset",
                                   value.dump()));
  // A key recorded by the folder but not set by this run (min_tau_mm) differs too.
  if (theirs.is_object())
    for (const auto& [key, value] : theirs.items())
      if (key != "preset" && !mine.contains(key)) differ.push_back(fmt::format("{} {} (this run: unset)", key, value.dump()));
  require(differ.empty(),
          "the work folder was made with another configuration: " + fmt::format("{}", fmt::join(differ, ", ")),
          path.string(),
          "use another --work folder for this configuration, or delete " + c.work_dir.string() + " to start over");
}

void record_phase_seconds(const ReconBenchmarkConfig& c, const std::string& phase, double seconds) {
  const std::filesystem::path path = c.work_dir / "phase_seconds.json";
  const io::TaskClaim claim = io::TaskClaim::wait_for(c.work_dir / "claims", "phase-seconds");
  nlohmann::json j = std::filesystem::exists(path) ? io::read_json_file(path) : nlohmann::json::object();
  const nlohmann::json before = j.contains(phase) && j[phase].is_object() ? j[phase] : nlohmann::json::object();
  j[phase] = {{"seconds", before.value("seconds", 0.0) + seconds}, {"runs", before.value("runs", 0) + 1}};
  io::write_json_file(path, j, 2);
}

}  // namespace binfuse::bench
