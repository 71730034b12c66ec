// The pictures of docs/nbv.md: bench-nbv's pooled curves (nbv_results_json) as line plots, one per
// metric and bin type, every view order a series and the all-view PSDF a flat line.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace binfuse::eval {

// Writes <img_dir>/nbv_completeness_<bin>.png, and nbv_detection_<bin>.png where that bin has
// detection numbers, for each bin of full, low and total that has curves; returns the files
// written, in that order. A strategy's null points are left out; a bin whose detection is null
// at every point of every strategy gets no detection plot. Each strategy keeps one colour in every
// plot; the legend sits in the lower right. Throws binfuse::Error naming `where` when `pooled` has
// no curves or no point (img_dir is then not made), naming img_dir when it cannot be a folder (a
// file in its place), and naming a file that cannot be written.
std::vector<std::filesystem::path> write_nbv_plots(const std::filesystem::path& img_dir, const nlohmann::json& pooled,
                                                   const std::string& where);

}  // namespace binfuse::eval
