#include "binfuse/eval/convergence.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "binfuse/core/error.h"

namespace binfuse::eval {

ConvergenceTracker::ConvergenceTracker(SignedDistanceFn exact_sdf, double band_mm)
    : exact_(std::move(exact_sdf)), band_(static_cast<float>(band_mm)) {
  require(std::isfinite(band_mm) && band_mm > 0.0, "the convergence band must be a positive number of mm",
          "band_mm", "use the truncation distance");
  require(static_cast<bool>(exact_), "no exact signed distance given", "convergence", "pass the truth's SDF");
}

ConvergencePoint ConvergenceTracker::measure(const fusion::SceneFusion& fusion, size_t views) {
  struct Item {
    uint64_t key;
    Eigen::Vector3f centre;
    float sdf;
    float exact;
  };
  std::vector<Item> items;
  fusion.visit_observed([&](uint32_t slot, uint32_t local, const Eigen::Vector3f& centre, float sdf) {
    items.push_back({(static_cast<uint64_t>(slot) << 32) | local, centre, sdf, std::numeric_limits<float>::quiet_NaN()});
  });
  std::vector<size_t> missing;
  for (size_t i = 0; i < items.size(); ++i) {
    const auto it = cache_.find(items[i].key);
    if (it != cache_.end())
      items[i].exact = it->second;
    else
      missing.push_back(i);
  }
  tbb::parallel_for(size_t{0}, missing.size(), [&](size_t m) {
    Item& item = items[missing[m]];
    item.exact = exact_(item.centre);
  });
  for (size_t i : missing) cache_.emplace(items[i].key, items[i].exact);

  ConvergencePoint p;
  p.views = views;
  double sum = 0.0;
  for (const Item& item : items) {
    if (!(std::abs(item.exact) <= band_)) continue;
    ++p.band_voxels;
    sum += std::abs(static_cast<double>(item.sdf) - item.exact);
  }
  p.mean_abs_error_mm = p.band_voxels > 0 ? sum / static_cast<double>(p.band_voxels)
                                          : std::numeric_limits<double>::quiet_NaN();
  curve_.push_back(p);
  return p;
}

nlohmann::json to_json(const std::vector<ConvergencePoint>& curve) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : curve)
    out.push_back({{"views", p.views},
                   {"band_voxels", p.band_voxels},
                   {"mean_abs_error_mm", std::isfinite(p.mean_abs_error_mm) ? nlohmann::json(p.mean_abs_error_mm)
                                                                            : nlohmann::json(nullptr)}});
  return out;
}

}  // namespace binfuse::eval
