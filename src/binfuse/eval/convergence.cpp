#include "binfuse/eval/convergence.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"

namespace binfuse::eval {

ExactVoxelDistances::ExactVoxelDistances(SignedDistanceFn exact_sdf, const fusion::GridConfig& grid)
    : exact_(std::move(exact_sdf)), grid_(grid) {
  require(static_cast<bool>(exact_), "no exact signed distance given", "convergence", "pass the truth's SDF");
  grid_.validate();
}

float* ExactVoxelDistances::block(const fusion::BlockIndex& b) {
  auto& slot = blocks_[fusion::pack_block_index(b)];
  if (!slot) {
    const size_t n = static_cast<size_t>(grid_.block_size) * static_cast<size_t>(grid_.block_size) *
                     static_cast<size_t>(grid_.block_size);
    slot = std::make_unique<float[]>(n);
    std::fill(slot.get(), slot.get() + n, kNotComputed);
  }
  return slot.get();
}

float ExactVoxelDistances::compute(const fusion::BlockIndex& b, size_t local) const {
  const int bs = grid_.block_size;
  const int l = static_cast<int>(local);
  const fusion::VoxelIndex v = b * bs + fusion::VoxelIndex(l % bs, (l / bs) % bs, l / (bs * bs));
  // The same float arithmetic as SparseGrid::voxel_centre.
  const Eigen::Vector3f centre =
      (v.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * static_cast<float>(grid_.voxel_size_mm);
  const float d = exact_(centre);
  return std::isnan(d) ? std::numeric_limits<float>::infinity() : d;
}

ConvergenceTracker::ConvergenceTracker(std::shared_ptr<ExactVoxelDistances> exact, double band_mm)
    : exact_(std::move(exact)), band_(static_cast<float>(band_mm)) {
  require(std::isfinite(band_mm) && band_mm > 0.0, "the convergence band must be a positive number of mm",
          "band_mm", "use the voxel size");
  require(exact_ != nullptr, "no exact signed distance given", "convergence", "pass the truth's SDF");
}

ConvergenceTracker::ConvergenceTracker(SignedDistanceFn exact_sdf, double band_mm, const fusion::GridConfig& grid)
    : ConvergenceTracker(std::make_shared<ExactVoxelDistances>(std::move(exact_sdf), grid), band_mm) {}

ConvergencePoint ConvergenceTracker::measure(const fusion::SceneFusion& fusion, size_t views) {
  const fusion::GridConfig& g = fusion.config().grid;
  require(g.voxel_size_mm == exact_->grid().voxel_size_mm && g.block_size == exact_->grid().block_size,
          "the volume's grid (voxel " + std::to_string(g.voxel_size_mm) + " mm, block " +
              std::to_string(g.block_size) + ") is not the exact-distance store's",
          "convergence", "measure volumes of one voxel size and block size with one store");
  const size_t blocks = fusion.num_blocks();
  const size_t per_block = static_cast<size_t>(g.block_size) * static_cast<size_t>(g.block_size) *
                           static_cast<size_t>(g.block_size);
  // The store's arrays are found (or made) here, one thread; each slot has its own block, so the
  // parallel pass below writes every array from one task only.
  std::vector<float*> exact_of(blocks);
  for (size_t s = 0; s < blocks; ++s) exact_of[s] = exact_->block(fusion.block_index(s));
  std::vector<double> sums(blocks, 0.0);
  std::vector<size_t> counts(blocks, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 16), [&](const tbb::blocked_range<size_t>& range) {
    std::vector<float> sdf(per_block);
    for (size_t s = range.begin(); s < range.end(); ++s) {
      fusion.observed_sdf(s, sdf);
      float* exact = exact_of[s];
      const fusion::BlockIndex b = fusion.block_index(s);
      double sum = 0.0;
      size_t count = 0;
      for (size_t l = 0; l < per_block; ++l) {
        if (std::isnan(sdf[l])) continue;  // not used by this method's surface
        if (std::isnan(exact[l])) exact[l] = exact_->compute(b, l);
        if (!(std::abs(exact[l]) <= band_)) continue;
        ++count;
        sum += std::abs(static_cast<double>(sdf[l]) - exact[l]);
      }
      sums[s] = sum;
      counts[s] = count;
    }
  });
  ConvergencePoint p;
  p.views = views;
  double sum = 0.0;
  for (size_t s = 0; s < blocks; ++s) {
    sum += sums[s];
    p.band_voxels += counts[s];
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
