// The planner's picture of the scene (docs/nbv.md): the PSDF volume summarised at block resolution
// (one cell per voxel block, 4 mm at 0.5 mm voxels and 8^3 blocks) over a region of interest (the
// bin), with what view planning needs to cast rays fast:
//   gain_bits  the expected information of one more observation, summed over the block's observed
//              voxels (Gaussian over mu and Beta over the inlier ratio, entropy.h), or for a block
//              never observed nor seen through, unknown_block_gain() (a block of surface at the
//              prior: sigma^2 = t^2 / 3, Beta(1, 1) before its first observation);
//   flags      seen free (a ray of an integrated view passed through it in front of its depth),
//              observed (the PSDF has observations there), surface (observed voxels within one
//              voxel of mu = 0: a sensor ray stops here), converged surface (at least
//              occluder_min_voxels of those pass the SPEC §8 gate);
//   normal     the mean gradient of mu over the surface voxels, for the match model's angles.
// The sparse PSDF grid stores only the truncation band, so free space is tracked here: without it
// the free air above the parts would look as unknown as the hidden side of a part.
#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/sparse_grid.h"
#include "binfuse/nbv/entropy.h"

namespace binfuse::nbv {

struct UtilityConfig {
  int ray_stride_px = 16;            // candidate rays: every 16th pixel of the left image, both axes
  int coverage_stride_px = 4;        // free-space carving: every 4th pixel of an integrated view
  double unknown_depth_mm = 12.0;    // a ray entering unseen space meets a surface within this (then stops)
  // tau of a predicted observation; 0 = the median geometric sigma of the first integrated view
  // (0.5 mm, the default sigma gate, before any view).
  double predicted_sigma_mm = 0.0;
  double converged_sigma_mm = 0.5;   // SPEC §8 gate of a converged voxel: sigma below,
  double converged_inlier = 0.3;     // a / (a + b) above (the library's default gate)
  int occluder_min_voxels = 8;       // converged surface voxels that make a block a converged surface
  double min_baseline_mm = 0.0;      // planner: a chosen camera centre is at least this far from the others
  void validate() const;             // Error naming the field
};

// The sensor at one candidate pose (world mm).
struct SensorPose {
  Pose T_world_left = Pose::Identity();
  Eigen::Vector3d right_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d projector_centre = Eigen::Vector3d::Zero();
};

// The sensor of a rig at a left-camera pose: right camera baseline_mm along the left camera's x
// axis (or the given right pose), projector halfway between (the Ensenso's layout and the simulator's
// convention, eval/truth_surface.h).
SensorPose sensor_pose(const Pose& T_world_left, double baseline_mm, const Pose* T_world_right = nullptr);

class UtilityGrid {
 public:
  enum Flag : uint8_t { kSeenFree = 1, kObserved = 2, kSurface = 4, kConverged = 8 };
  struct Cell {
    float gain_bits = 0.0f;
    uint8_t flags = 0;
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  };

  // roi_mm: the region planned for (world mm). grid: the PSDF grid's voxel and block size;
  // truncation_mm and kappa: the fusion's (they set the unknown block's gain). pi0: the inlier
  // probability of a first observation (the match model's overall rate). Throws binfuse::Error
  // naming the field for an empty ROI or one over 2^24 cells, or unusable values.
  UtilityGrid(const Eigen::AlignedBox3d& roi_mm, const fusion::GridConfig& grid, double truncation_mm, double kappa,
              double pi0, const UtilityConfig& config = {});

  // Marks the cells that rays of this depth map cross in front of (depth - truncation) as seen free
  // (every coverage_stride_px-th pixel). On the first call with predicted_sigma_mm = 0, sigma_mm
  // (when not empty) fixes tau to its median.
  void carve(const DepthImage& depth_mm, const Camera& camera, const Pose& T_world_camera,
             const FloatImage& sigma_mm = {});
  // Recomputes the cells of these PSDF blocks (packed keys, fusion/block_index.h) from the grid, or
  // of every block of the grid when keys is empty. Blocks outside the ROI are ignored.
  void refresh(const fusion::SparseGrid<fusion::PsdfVoxel>& grid, std::span<const uint64_t> keys = {});

  // sum of gain_bits over the ROI, unknown cells at unknown_block_gain(): what is left to learn.
  double uncertainty_bits() const;
  double unknown_block_gain() const { return unknown_gain_; }
  double voxel_gain(const fusion::PsdfVoxel& v) const;  // bits; unknown_voxel_gain() for count 0
  double unknown_voxel_gain() const { return unknown_voxel_gain_; }
  double tau_mm() const { return tau_mm_; }

  // Cell access (cell coordinates are block coordinates minus origin()).
  const Eigen::Vector3i& dims() const { return dims_; }
  const Eigen::Vector3i& origin() const { return origin_; }  // block coordinates of cell (0, 0, 0)
  double cell_mm() const { return cell_mm_; }
  const Cell& cell(const Eigen::Vector3i& c) const { return cells_[index(c)]; }
  bool inside(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < dims_.array()).all();
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p_mm) const;  // may lie outside
  Eigen::Vector3d cell_centre(const Eigen::Vector3i& c) const;
  // Gain of a cell as the utility reads it (unknown: unknown_block_gain(), free: 0).
  double cell_gain(const Cell& c) const {
    if (c.flags & kObserved) return c.gain_bits;
    return (c.flags & kSeenFree) ? 0.0 : unknown_gain_;
  }
  const Eigen::AlignedBox3d& box() const { return box_; }  // the cells' extent (the ROI rounded out to blocks)
  const UtilityConfig& config() const { return config_; }

 private:
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * static_cast<size_t>(dims_.y()) + static_cast<size_t>(c.y())) *
               static_cast<size_t>(dims_.x()) + static_cast<size_t>(c.x());
  }
  void refresh_block(const fusion::SparseGrid<fusion::PsdfVoxel>& grid, uint32_t slot, const fusion::BlockIndex& b);
  void set_tau(double tau_mm);

  UtilityConfig config_;
  double cell_mm_ = 4.0, voxel_mm_ = 0.5, truncation_mm_ = 1.5, kappa_ = 10.0, pi0_ = 1.0;
  int block_size_ = 8;
  Eigen::Vector3i origin_, dims_;
  Eigen::AlignedBox3d box_;
  std::vector<Cell> cells_;
  BetaGainTable beta_gain_;
  double tau_mm_ = 0.5;
  bool tau_fixed_ = false;
  double unknown_voxel_gain_ = 0.0, unknown_gain_ = 0.0;
};

}  // namespace binfuse::nbv
