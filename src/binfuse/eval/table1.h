// The paper's Table 1 from per-scene evaluations (SceneEvaluation::to_json()): pooled over the
// scenes of each bin type ("full", "low", "total") and category ("large_size", "complex_shape",
// "high_gloss", "all"): mean distance = sum of inlier distances / inliers, outlier % = outliers /
// truth samples, completeness = reached samples / truth samples (so large scenes weigh more,
// as when the paper pools the vertices of a category). Also the mean convergence curve per bin
// and method (paper Fig. 8).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

namespace binfuse::eval {

// table1[bin][category][method] = {mean_distance_mm, outlier_pct, outlier_pct_of_vertices,
// completeness_pct, scenes}. Scenes of another bin type than full / low only enter "total".
nlohmann::json make_table1(const std::vector<nlohmann::json>& scenes);

// convergence[bin][method] = [{views, mean_abs_error_mm, scenes}] (mean over the scenes that have
// the point).
nlohmann::json make_convergence_table(const std::vector<nlohmann::json>& scenes);

}  // namespace binfuse::eval
