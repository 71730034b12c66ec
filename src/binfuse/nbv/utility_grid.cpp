#include "binfuse/nbv/utility_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "binfuse/core/error.h"
#include "binfuse/nbv/cell_walk.h"

namespace binfuse::nbv {

void UtilityConfig::validate() const {
  require(ray_stride_px >= 1 && ray_stride_px <= 256, "the candidate ray stride must be 1..256 pixels",
          "ray_stride_px", "use e.g. 16 (80 x 64 rays at 1280 x 1024)");
  require(coverage_stride_px >= 1 && coverage_stride_px <= 256, "the carving stride must be 1..256 pixels",
          "coverage_stride_px", "use e.g. 4");
  require(std::isfinite(unknown_depth_mm) && unknown_depth_mm > 0.0, "unknown_depth_mm must be > 0",
          "unknown_depth_mm", "use e.g. 12");
  require(std::isfinite(predicted_sigma_mm) && predicted_sigma_mm >= 0.0,
          "predicted_sigma_mm must be >= 0 (0 = from the first view)", "predicted_sigma_mm", "use 0 or e.g. 0.3");
  require(std::isfinite(converged_sigma_mm) && converged_sigma_mm > 0.0, "converged_sigma_mm must be > 0",
          "converged_sigma_mm", "use the surface gate's sigma_thr, e.g. 0.5");
  require(std::isfinite(converged_inlier) && converged_inlier >= 0.0 && converged_inlier < 1.0,
          "converged_inlier must be in [0, 1)", "converged_inlier", "use the surface gate's pi_thr, e.g. 0.3");
  require(occluder_min_voxels >= 1, "occluder_min_voxels must be >= 1", "occluder_min_voxels", "use e.g. 8");
  require(std::isfinite(min_baseline_mm) && min_baseline_mm >= 0.0, "the minimum baseline between views must be >= 0 mm",
          "min_baseline_mm", "use 0 (none) or a distance in mm");
}

SensorPose sensor_pose(const Pose& T_world_left, double baseline_mm, const Pose* T_world_right) {
  SensorPose s;
  s.T_world_left = T_world_left;
  s.right_centre = T_world_right ? T_world_right->translation() : T_world_left * Eigen::Vector3d(baseline_mm, 0, 0);
  s.projector_centre = 0.5 * (T_world_left.translation() + s.right_centre);
  return s;
}

UtilityGrid::UtilityGrid(const Eigen::AlignedBox3d& roi_mm, const fusion::GridConfig& grid, double truncation_mm,
                         double kappa, double pi0, const UtilityConfig& config)
    : config_(config) {
  config_.validate();
  grid.validate();
  require(std::isfinite(truncation_mm) && truncation_mm > 0.0, "the truncation must be > 0 mm", "truncation_mm",
          "pass the fusion's truncation, e.g. 1.5");
  require(std::isfinite(kappa) && kappa > 0.0, "kappa must be > 0", "kappa", "pass the PSDF's kappa, e.g. 10");
  require(!roi_mm.isEmpty() && roi_mm.min().allFinite() && roi_mm.max().allFinite() && (roi_mm.sizes().array() > 0).all(),
          "the region of interest is empty or not finite", "roi_mm", "give a box with min < max on every axis, mm");
  voxel_mm_ = grid.voxel_size_mm;
  block_size_ = grid.block_size;
  cell_mm_ = voxel_mm_ * block_size_;
  truncation_mm_ = truncation_mm;
  kappa_ = kappa;
  pi0_ = std::clamp(pi0, 1e-4, 1.0 - 1e-4);
  for (int k = 0; k < 3; ++k) {
    origin_[k] = static_cast<int>(std::floor(roi_mm.min()[k] / cell_mm_));
    dims_[k] = static_cast<int>(std::floor(roi_mm.max()[k] / cell_mm_)) - origin_[k] + 1;
  }
  const double cells = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
  require(cells <= double(1 << 23),
          "the region of interest holds " + std::to_string(static_cast<long long>(cells)) +
              " blocks, more than the planner's 8 M",
          "roi_mm", "crop the region to the bin, or plan at a larger voxel size");
  box_ = Eigen::AlignedBox3d(origin_.cast<double>() * cell_mm_, (origin_ + dims_).cast<double>() * cell_mm_);
  cells_.assign(static_cast<size_t>(cells), Cell{});
  set_tau(config_.predicted_sigma_mm > 0.0 ? config_.predicted_sigma_mm : config_.converged_sigma_mm);
}

void UtilityGrid::set_tau(double tau_mm) {
  tau_mm_ = tau_mm;
  const double tau2 = tau_mm * tau_mm;
  const double prior_sigma2 = truncation_mm_ * truncation_mm_ / 3.0;  // uniform on [-t, t]
  // From Beta(1, 1) (entropy 0) to the first observation's Beta(kappa pi0, kappa (1 - pi0)).
  const double first_beta = -beta_entropy(kappa_ * pi0_, kappa_ * (1.0 - pi0_)) / std::log(2.0);
  unknown_voxel_gain_ = gaussian_information_gain(prior_sigma2, tau2) + first_beta;
  const double band_fraction = std::min(1.0, 2.0 * truncation_mm_ / cell_mm_);
  unknown_gain_ = unknown_voxel_gain_ * std::pow(block_size_, 3) * band_fraction;
}

Eigen::Vector3i UtilityGrid::cell_of(const Eigen::Vector3d& p_mm) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p_mm.x() / cell_mm_)), static_cast<int>(std::floor(p_mm.y() / cell_mm_)),
                         static_cast<int>(std::floor(p_mm.z() / cell_mm_))) -
         origin_;
}

Eigen::Vector3d UtilityGrid::cell_centre(const Eigen::Vector3i& c) const {
  return ((origin_ + c).cast<double>() + Eigen::Vector3d::Constant(0.5)) * cell_mm_;
}

double UtilityGrid::voxel_gain(const fusion::PsdfVoxel& v) const {
  if (v.count == 0) return unknown_voxel_gain_;
  return gaussian_information_gain(v.sigma2, tau_mm_ * tau_mm_) + beta_gain_(v.a, v.b);
}

void UtilityGrid::carve(const DepthImage& depth_mm, const Camera& camera, const Pose& T_world_camera,
                        const FloatImage& sigma_mm) {
  require(depth_mm.cols == camera.width && depth_mm.rows == camera.height,
          "the depth map's size differs from the camera's", "utility grid carve", "pass the view's own camera");
  if (!tau_fixed_ && config_.predicted_sigma_mm == 0.0 && !sigma_mm.empty()) {
    std::vector<float> s;
    for (int y = 0; y < sigma_mm.rows; ++y)
      for (int x = 0; x < sigma_mm.cols; ++x)
        if (const float v = sigma_mm(y, x); std::isfinite(v) && v > 0.0f) s.push_back(v);
    if (!s.empty()) {
      std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
      set_tau(std::max(1e-3, static_cast<double>(s[s.size() / 2])));
      tau_fixed_ = true;
    }
  }
  const Eigen::Vector3d centre = T_world_camera.translation() - box_.min();
  const Eigen::Matrix3d R = T_world_camera.linear();
  const int s = config_.coverage_stride_px;
  const int rows = (depth_mm.rows + s - 1) / s;
  const Eigen::AlignedBox3d local(Eigen::Vector3d::Zero(), box_.max() - box_.min());
  tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& r) {
    for (int row = r.begin(); row < r.end(); ++row) {
      const int y = row * s + s / 2 < depth_mm.rows ? row * s + s / 2 : row * s;
      for (int x = s / 2; x < depth_mm.cols; x += s) {
        const float z = depth_mm(y, x);
        if (!is_valid_depth(z)) continue;
        const Eigen::Vector3d dir = R * camera.backproject(x, y, z);  // t = 1 at the measured point
        const double length = dir.norm();
        const double t_free = 1.0 - truncation_mm_ / length;
        double t_in = 0.0, t_out = t_free;
        if (!(t_free > 0.0) || !clip_to_box(local, centre, dir, t_in, t_out)) continue;
        walk_cells(centre, dir, t_in, t_out, cell_mm_, [&](const Eigen::Vector3i& c, double, double t_exit) {
          if (t_exit < t_free && inside(c)) std::atomic_ref<uint8_t>(cells_[index(c)].flags).fetch_or(kSeenFree, std::memory_order_relaxed);
          return true;
        });
      }
    }
  });
}

void UtilityGrid::refresh_block(const fusion::SparseGrid<fusion::PsdfVoxel>& grid, uint32_t slot,
                                const fusion::BlockIndex& b) {
  const Eigen::Vector3i c = b - origin_;
  if (!inside(c)) return;
  const fusion::PsdfVoxel* v = grid.block(slot);
  const int n = block_size_;
  const auto vox = static_cast<float>(voxel_mm_);
  const auto sigma_thr2 = static_cast<float>(config_.converged_sigma_mm * config_.converged_sigma_mm);
  const auto pi_thr = static_cast<float>(config_.converged_inlier);
  auto at = [&](int x, int y, int z) -> const fusion::PsdfVoxel& { return v[(z * n + y) * n + x]; };
  double gain = 0.0;
  int observed = 0, surface = 0, converged = 0;
  Eigen::Vector3f gradient = Eigen::Vector3f::Zero();
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const fusion::PsdfVoxel& p = at(x, y, z);
        if (p.count == 0) continue;
        ++observed;
        gain += voxel_gain(p);
        if (!(std::abs(p.mu) < vox)) continue;
        ++surface;
        converged += (p.sigma2 < sigma_thr2 && p.a > pi_thr * (p.a + p.b)) ? 1 : 0;
        const int xyz[3] = {x, y, z};
        for (int k = 0; k < 3; ++k) {
          int lo[3] = {x, y, z}, hi[3] = {x, y, z};
          lo[k] = std::max(0, xyz[k] - 1);
          hi[k] = std::min(n - 1, xyz[k] + 1);
          const fusion::PsdfVoxel& a = at(lo[0], lo[1], lo[2]);
          const fusion::PsdfVoxel& bb = at(hi[0], hi[1], hi[2]);
          if (a.count > 0 && bb.count > 0 && hi[k] > lo[k]) gradient[k] += (bb.mu - a.mu) / static_cast<float>(hi[k] - lo[k]);
        }
      }
  Cell& cell = cells_[index(c)];
  cell.gain_bits = static_cast<float>(gain);
  cell.flags = static_cast<uint8_t>((cell.flags & kSeenFree) | (observed > 0 ? kObserved : 0) |
                                    (surface > 0 ? kSurface : 0) |
                                    (converged >= config_.occluder_min_voxels ? kConverged : 0));
  const float norm = gradient.norm();
  cell.normal = norm > 0.0f ? Eigen::Vector3f(gradient / norm) : Eigen::Vector3f::Zero();
}

void UtilityGrid::refresh(const fusion::SparseGrid<fusion::PsdfVoxel>& grid, std::span<const uint64_t> keys) {
  require(grid.block_size() == block_size_ && std::abs(grid.voxel_size() - voxel_mm_) < 1e-6 * voxel_mm_,
          "the PSDF grid's voxel or block size differs from the utility grid's", "utility grid refresh",
          "build the utility grid with the volume's GridConfig");
  tau_fixed_ = true;  // gains computed from here on must all use one tau
  if (keys.empty()) {
    const auto& blocks = grid.block_indices();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i < r.end(); ++i) refresh_block(grid, static_cast<uint32_t>(i), blocks[i]);
    });
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, keys.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const fusion::BlockIndex b = fusion::unpack_block_index(keys[i]);
      const uint32_t slot = grid.find_slot(b);
      if (slot != fusion::BlockHashMap::kNotFound) refresh_block(grid, slot, b);
    }
  });
}

double UtilityGrid::uncertainty_bits() const {
  double sum = 0.0;
  for (const Cell& c : cells_) sum += cell_gain(c);
  return sum;
}

}  // namespace binfuse::nbv
