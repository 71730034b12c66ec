// docs/results.md and docs/results.json of the benchmarks: Table 1 (bench-recon), the convergence
// plots (Fig. 8), the train-split sweep, and Table 2 when bench-detect has added it to results.json.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace binfuse::report {

struct ReconReport {
  nlohmann::json table1, convergence, train, settings;
  nlohmann::json detection;  // bench-detect's JSON (its "table2" and the rest), or null
  std::vector<nlohmann::json> scenes;
  std::vector<std::string> missing;  // test scenes without results
  nlohmann::json phase_seconds;      // <work>/phase_seconds.json (bench::record_phase_seconds), or null
  std::string commit;
};

// `git rev-parse --short HEAD` in the working directory, or "unknown".
std::string current_commit();

// Merges the report into <out>/results.json (keys other than the recon ones, such as table2, are
// kept) and rewrites <out>/results.md from it; the plots go to <out>/img/results_*.png.
void write_recon_report(const std::filesystem::path& out, const ReconReport& report);

// Sets results[key] = value in the results.json at `path` (created when missing; other keys kept),
// atomically; bench-nbv's --results writes its "nbv" section this way. Error naming the file when
// it exists but is not a JSON object.
void merge_results_section(const std::filesystem::path& path, const std::string& key, const nlohmann::json& value);

// Rewrites <out>/results.md from <out>/results.json (also after bench-detect added table2).
void write_results_markdown(const std::filesystem::path& out);

}  // namespace binfuse::report
