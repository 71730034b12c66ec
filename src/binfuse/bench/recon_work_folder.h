// The work folder of the reconstruction benchmark (recon_benchmark.h) keeps one configuration in
// <work>/bench.json: everything that makes the results of two runs incomparable. Resuming a work
// folder with another configuration would silently mix scales, voxel sizes or parts in one table,
// so it is refused, naming what differs.
#pragma once

#include <nlohmann/json.hpp>

#include "binfuse/bench/recon_benchmark.h"

namespace binfuse::bench {

// {"preset", "scale", "voxel_size_mm", "truncation_mm", "sdf_distance", "parts", "full_bins",
//  "low_bins", "train_per_bin", "views", "seed"} and, when set, "min_tau_mm": the contents of bench.json.
nlohmann::json work_configuration(const ReconBenchmarkConfig& config);

// Creates the work folder and writes bench.json when there is none (under the claim "bench-json",
// io::TaskClaim, so that two processes starting at once agree); otherwise throws
// binfuse::Error when any key but "preset" differs from (or is missing in) the recorded one, or the
// recorded one has a key this configuration does not set.
void check_work_folder(const ReconBenchmarkConfig& config);

// Adds `seconds` to the phase's total in <work>/phase_seconds.json ({"<phase>": {"seconds": total,
// "runs": n}}; a resumed phase adds the time of each run), under the claim "phase-seconds". The
// report shows the totals as the run time of every phase.
void record_phase_seconds(const ReconBenchmarkConfig& config, const std::string& phase, double seconds);

}  // namespace binfuse::bench
