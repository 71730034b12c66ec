#include "binfuse/core/hash.h"
#include "binfuse/sim/projector.h"

#include <array>
#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::sim {

namespace {

double unit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

}  // namespace

void ProjectorConfig::validate() const {
  require(dot_cell_px > 0.5, "dot cell must be larger than half a pixel", "dot_cell_px",
          "use about 2.5 pixels");
  require(dot_density > 0.0 && dot_density <= 1.0, "dot density must be in (0, 1]", "dot_density",
          "use for example 0.5");
  require(dot_radius_cells > 0.0 && dot_radius_cells < 1.0, "dot radius must be in (0, 1) cells",
          "dot_radius_cells", "use for example 0.28");
  require(background_level >= 0.0 && background_level < 1.0 && ambient >= 0.0,
          "background level must be in [0, 1) and ambient >= 0", "background_level / ambient",
          "use small non-negative values");
  require(reference_distance_mm > 0.0, "reference distance must be positive",
          "reference_distance_mm", "use 450");
}

DotPattern::DotPattern(const ProjectorConfig& config, double fx_px) : config_(config) {
  config.validate();
  cell_ = config.dot_cell_px / fx_px;
  sigma_ = config.dot_radius_cells * cell_;
}

namespace {

// The dots of a cell's 3 x 3 neighbourhood (centres in cells, in the order value() sums them).
// They depend only on the cell, the pattern seed and the density, so they are cached per thread:
// neighbouring pixels (a cell spans 2.5 of them) and the sprayed pair reuse them instead of
// hashing nine cells again. Direct-mapped, a few entries, so that a mirror bounce's lookup
// elsewhere does not evict the camera ray's cell.
struct Neighbourhood {
  bool valid = false;
  int64_t ia = 0, ib = 0;
  uint64_t seed = 0;
  double density = 0.0;
  int count = 0;
  double ca[9], cb[9];
};

const Neighbourhood& dots_around(int64_t ia, int64_t ib, uint64_t seed, double density) {
  thread_local std::array<Neighbourhood, 8> cache;
  Neighbourhood& n = cache[static_cast<size_t>((ia * 3 + ib * 5) & 7)];
  if (n.valid && n.ia == ia && n.ib == ib && n.seed == seed && n.density == density) return n;
  n.valid = true, n.ia = ia, n.ib = ib, n.seed = seed, n.density = density, n.count = 0;
  for (int64_t dj = -1; dj <= 1; ++dj)
    for (int64_t di = -1; di <= 1; ++di) {
      const uint64_t key = static_cast<uint64_t>(ia + di) * 0x8DA6B343ull ^
                           static_cast<uint64_t>(ib + dj) * 0xD8163841ull ^ seed;
      const uint64_t h = splitmix64(key);
      if (unit(h) >= density) continue;
      const uint64_t h2 = splitmix64(h);
      // Dot centre jittered inside its cell (kept 0.2 cells from the border).
      n.ca[n.count] = static_cast<double>(ia + di) + 0.2 + 0.6 * unit(h2);
      n.cb[n.count] = static_cast<double>(ib + dj) + 0.2 + 0.6 * unit(splitmix64(h2));
      ++n.count;
    }
  return n;
}

}  // namespace

double DotPattern::value(const Eigen::Vector3d& p, double footprint_rad) const {
  if (p.z() <= 0.0) return 0.0;
  const double a = p.x() / p.z() / cell_, b = p.y() / p.z() / cell_;  // in cells
  const auto ia = static_cast<int64_t>(std::floor(a)), ib = static_cast<int64_t>(std::floor(b));
  // Blurring a Gaussian dot by the footprint widens it and keeps its energy.
  const double s2 = (sigma_ * sigma_ + footprint_rad * footprint_rad) / (cell_ * cell_);
  const double gain = (sigma_ * sigma_) / (cell_ * cell_) / s2;
  const Neighbourhood& n = dots_around(ia, ib, config_.seed, config_.dot_density);
  double dots = 0.0;
  for (int q = 0; q < n.count; ++q) {
    const double d2 = (a - n.ca[q]) * (a - n.ca[q]) + (b - n.cb[q]) * (b - n.cb[q]);
    dots += gain * std::exp(-0.5 * d2 / s2);
  }
  dots = std::min(dots, 1.0);
  return config_.background_level + (1.0 - config_.background_level) * dots;
}

}  // namespace binfuse::sim
