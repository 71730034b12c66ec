#include "binfuse/bench/recon_benchmark.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "binfuse/bench/recon_work_folder.h"
#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/sim/parts.h"

namespace binfuse::bench {

void ReconBenchmarkConfig::validate() const {
  fusion.validate();
  require(full_bins >= 0 && low_bins >= 0 && full_bins + low_bins >= 1, "no bins to simulate",
          "full_bins / low_bins", "use e.g. 3 and 2");
  require(train_per_bin >= 1, "the train split needs at least one scene per bin type", "train_per_bin", "use 1");
  // benchmark_scenes takes the first train_per_bin scenes of each bin type for training, so a bin
  // type that is simulated needs at least that many bins (F5: checked before bench.json is written).
  const int most_train = full_bins > 0 && low_bins > 0 ? std::min(full_bins, low_bins) : std::max(full_bins, low_bins);
  require(train_per_bin <= most_train,
          fmt::format("the train split takes the first {} scenes of each bin type, but there are {} full and {} low "
                      "bins per part",
                      train_per_bin, full_bins, low_bins),
          "train_per_bin",
          fmt::format("use at most {} (the fewest bins of a simulated bin type), or more bins", most_train));
  require(std::isfinite(image_scale) && image_scale > 0.0 && image_scale <= 1.0,
          fmt::format("image scale must be in (0, 1], got {}", image_scale), "image_scale",
          "use 1 (the full 1280x1024 images, the paper's) or e.g. 0.25 (--preset quick)");
  require(jobs >= 1, "jobs must be at least 1", "jobs", "use 1 or the number of scenes to run at once");
  require(views_per_scene >= 0, "the number of views per scene must be >= 0 (0 = the whole dome)", "views_per_scene", "use 0");
  require(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
          fmt::format("{}/{} is not a shard i/n with 0 <= i < n", shard_index, shard_count),
          "shard_index / shard_count", "use e.g. 0/4 ... 3/4, or 0/1 for all");
  if (sweep) {
    eval::GateSweepConfig grid;
    grid.fusion = fusion;
    grid.kappas = sweep_kappas;
    grid.sigma_thresholds_mm = sweep_sigma_thresholds_mm;
    grid.inlier_thresholds = sweep_inlier_thresholds;
    grid.validate();
  }
  const auto names = sim::part_names();
  for (const auto& p : parts)
    require(std::find(names.begin(), names.end(), p) != names.end(), "unknown part '" + p + "'", "parts",
            "use parts of " + fmt::format("{}", fmt::join(names, ",")));
}

ReconPreset recon_preset(const std::string& name, const std::string& where) {
  // At 0.25 scale a pixel covers about 1.7 mm at 450 mm; at full scale 0.43 mm (the paper's
  // 0.5 mm voxels, truncation 3 voxels).
  // The paper preset's finer grid: on the first grid (the default) the rule's closest pi_thr 0.5
  // gate missed W_thr's train completeness by 0.01 point (docs/evaluation.md).
  // The paper preset's distance: on the paper-scale train split the incidence-scaled one lowered
  // every method's band error and, with its own sweep, met more of issue 13's targets than the
  // projective one (docs/evaluation.md, "On the paper-scale train split"). The quick preset was
  // not measured with it and keeps SPEC §6's projective distance.
  if (name == "paper")
    return {1.0, 0.5, 1.5, fusion::SdfDistance::incidence, {5, 10, 20, 40}, {0.3, 0.4, 0.5, 0.6, 0.7}};
  if (name == "quick") return {0.25, 1.5, 4.5, fusion::SdfDistance::projective};
  throw Error("unknown preset '" + name + "'", where, "use paper or quick");
}

std::vector<std::string> parts_from_string(const std::string& spec, const std::string& where) {
  const auto names = sim::part_names();
  if (spec == "all") return names;
  std::vector<std::string> out;
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, ',');) {
    require(std::find(names.begin(), names.end(), p) != names.end(), "unknown part '" + p + "'", where,
            "use all or a comma-separated list of " + fmt::format("{}", fmt::join(names, ",")));
    out.push_back(p);
  }
  return out;
}

std::pair<int, int> shard_from_string(const std::string& s, const std::string& where) {
  int i = -1, n = 0;
  char slash = 0;
  std::stringstream ss(s);
  ss >> i >> slash >> n;
  require(!ss.fail() && slash == '/' && n >= 1 && i >= 0 && i < n && ss.peek() == EOF,
          "'" + s + "' is not a shard i/n with 0 <= i < n", where, "use e.g. 0/4 ... 3/4, or 0/1 for all");
  return {i, n};
}

namespace {
constexpr ReconPhase kPhases[] = {ReconPhase::simulate, ReconPhase::train, ReconPhase::test, ReconPhase::report};
}  // namespace

std::string to_string(ReconPhase phase) {
  switch (phase) {
    case ReconPhase::simulate: return "simulate";
    case ReconPhase::train: return "train";
    case ReconPhase::test: return "test";
    case ReconPhase::report: return "report";
  }
  return "?";
}

std::vector<ReconPhase> recon_phases_from_string(const std::string& name, const std::string& where) {
  if (name == "all") return {std::begin(kPhases), std::end(kPhases)};
  for (const ReconPhase p : kPhases)
    if (to_string(p) == name) return {p};
  throw Error("unknown phase '" + name + "'", where, "use all, simulate, train, test or report");
}

std::filesystem::path BenchmarkScene::dir(const std::filesystem::path& data_dir) const {
  return data_dir / part / ("Scene_" + std::to_string(number));
}

std::string BenchmarkScene::id() const { return part + "_Scene_" + std::to_string(number); }

std::vector<BenchmarkScene> benchmark_scenes(const ReconBenchmarkConfig& c) {
  std::vector<BenchmarkScene> out;
  for (const auto& part : c.parts) {
    for (int k = 0; k < c.full_bins; ++k) out.push_back({part, 1 + k, "full", k < c.train_per_bin});
    for (int k = 0; k < c.low_bins; ++k) out.push_back({part, 1 + c.full_bins + k, "low", k < c.train_per_bin});
  }
  return out;
}

void run_recon_benchmark(const ReconBenchmarkConfig& c, const std::vector<ReconPhase>& phases, std::ostream& log,
                         std::ostream& warnings) {
  c.validate();
  check_work_folder(c);
  ThreadLimit threads(c.threads);
  using clock = std::chrono::steady_clock;
  const auto seconds_since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  const auto t0 = clock::now();
  for (const ReconPhase phase : phases) {
    const auto t = clock::now();
    log << "== bench-recon: " << to_string(phase) << "\n" << std::flush;
    switch (phase) {
      case ReconPhase::simulate: simulate_benchmark(c, log); break;
      case ReconPhase::train: train_benchmark(c, log); break;
      case ReconPhase::test: test_benchmark(c, log); break;
      case ReconPhase::report: {
        const std::vector<std::string> missing = report_benchmark(c);
        if (!missing.empty())
          warnings << "warning: " << missing.size() << " test scenes have no results yet: "
                   << fmt::format("{}", fmt::join(missing, ", ")) << "\n";
        break;
      }
    }
    const double seconds = seconds_since(t);
    if (phase != ReconPhase::report) record_phase_seconds(c, to_string(phase), seconds);
    log << fmt::format("== {} done in {:.1f} s\n", to_string(phase), seconds);
  }
  log << fmt::format("bench-recon: {:.1f} s in all\n", seconds_since(t0));
}

}  // namespace binfuse::bench
