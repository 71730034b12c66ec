// Text tables of reconstruction results in the layout of the paper's Table 1 (shared by
// `binfuse eval` and `binfuse bench-recon`).
#pragma once

#include <string>

#include "binfuse/eval/scene_evaluation.h"

namespace binfuse::report {

// The paper's Table 1 totals (TSDF, TSDF w/ W_thr, ours) for comparison lines.
struct PaperFigures {
  const char* method;
  double mean_distance_mm, outlier_pct, completeness_pct;
};
inline constexpr PaperFigures kPaperTable1[] = {
    {"tsdf", 0.52, 10.1, 95.1}, {"tsdf-wthr", 0.39, 1.56, 89.5}, {"psdf", 0.34, 1.57, 91.1}};

// One row per method: mean distance, outliers (per truth sample and per vertex), completeness,
// vertices, fusion time.
std::string format_scene_table(const eval::SceneEvaluation& e);

}  // namespace binfuse::report
