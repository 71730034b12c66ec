#include "binfuse/geometry/sigma_statistics.h"

#include <algorithm>
#include <vector>

namespace binfuse::geometry {

double median_sigma_mm(const FloatImage& sigma_mm) {
  std::vector<float> valid;
  for (int y = 0; y < sigma_mm.rows; ++y)
    for (int x = 0; x < sigma_mm.cols; ++x)
      if (sigma_mm(y, x) > 0.0f) valid.push_back(sigma_mm(y, x));
  if (valid.empty()) return 0.0;
  const auto middle = valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2);
  std::nth_element(valid.begin(), middle, valid.end());
  return *middle;
}

nlohmann::json to_json(const GeometricUncertaintyStats& stats) {
  return {{"points", stats.points},
          {"estimated", stats.estimated},
          {"too_few_neighbours", stats.too_few_neighbours},
          {"degenerate", stats.degenerate},
          {"ill_conditioned", stats.ill_conditioned},
          {"window_limited", stats.window_limited},
          {"negative_clamped", stats.negative_clamped},
          {"floored", stats.floored}};
}

}  // namespace binfuse::geometry
