#include "binfuse/nbv/view_utility.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "binfuse/nbv/cell_walk.h"

namespace binfuse::nbv {

namespace {

// True when nothing of the grid's surface cells lies between cell `from` (exclusive, with its
// 26 neighbours: the surface a point lies on must not hide it from itself) and `eye`.
bool visible_from(const UtilityGrid& grid, const Eigen::Vector3i& from, const Eigen::Vector3d& point,
                  const Eigen::Vector3d& eye) {
  const Eigen::Vector3d o = point - grid.box().min();
  const Eigen::Vector3d dir = eye - point;
  double t_in = 0.0, t_out = 1.0;
  const Eigen::AlignedBox3d local(Eigen::Vector3d::Zero(), grid.box().max() - grid.box().min());
  if (!clip_to_box(local, o, dir, t_in, t_out)) return true;
  bool free = true;
  walk_cells(o, dir, t_in, t_out, grid.cell_mm(), [&](const Eigen::Vector3i& c, double, double) {
    if (!grid.inside(c)) return true;
    if (((c - from).cwiseAbs().array() <= 1).all()) return true;
    if (grid.cell(c).flags & UtilityGrid::kSurface) {
      free = false;
      return false;
    }
    return true;
  });
  return free;
}

}  // namespace

ViewUtility view_utility(const UtilityGrid& grid, const MatchModel& model, const Camera& camera, const SensorPose& pose) {
  ViewUtility u;
  const int s = grid.config().ray_stride_px;
  const Eigen::Vector3d left = pose.T_world_left.translation();
  const Eigen::Vector3d o = left - grid.box().min();
  const Eigen::Matrix3d R = pose.T_world_left.linear();
  const Eigen::AlignedBox3d local(Eigen::Vector3d::Zero(), grid.box().max() - grid.box().min());
  const double p0 = model.overall_rate();
  const double unknown_limit = grid.config().unknown_depth_mm;
  double match_sum = 0.0;
  const double footprint = double(s) * s / (camera.fx * camera.fy * grid.cell_mm() * grid.cell_mm());
  for (int y = s / 2; y < camera.height; y += s)
    for (int x = s / 2; x < camera.width; x += s) {
      ++u.rays;
      const Eigen::Vector3d dir = (R * camera.backproject(x, y, 1.0)).normalized();  // t in mm
      double t_in = 0.0, t_out = 1e9;
      if (!clip_to_box(local, o, dir, t_in, t_out)) continue;
      ++u.rays_in_roi;
      double gain = 0.0, unknown_mm = 0.0;
      bool on_surface = false;
      Eigen::Vector3i end;
      walk_cells(o, dir, t_in, t_out, grid.cell_mm(), [&](const Eigen::Vector3i& c, double t_enter, double t_exit) {
        if (!grid.inside(c)) return true;  // rounding at the box faces
        const UtilityGrid::Cell& cell = grid.cell(c);
        // The ray stands for its s x s pixels: at distance t they cover (s t / f)^2 mm^2, which is
        // that many cells' cross-sections (fewer than one where neighbouring rays share a cell).
        const double mid = 0.5 * (t_enter + t_exit);
        gain += grid.cell_gain(cell) * footprint * mid * mid;
        if (cell.flags & UtilityGrid::kSurface) {
          on_surface = true;
          end = c;
          return false;
        }
        if (!(cell.flags & (UtilityGrid::kObserved | UtilityGrid::kSeenFree))) {
          unknown_mm += t_exit - t_enter;
          if (unknown_mm >= unknown_limit) return false;
        }
        return true;
      });
      double weight = p0;
      if (on_surface) {
        ++u.rays_ending_on_surface;
        const Eigen::Vector3d point = grid.cell_centre(end);
        const Eigen::Vector3f n = grid.cell(end).normal;
        if (!visible_from(grid, end, point, pose.right_centre) || !visible_from(grid, end, point, pose.projector_centre)) {
          ++u.rays_occluded;
          weight = 0.0;
        } else if (n.squaredNorm() > 0.0f) {
          weight = model.probability(match_geometry(point, n.cast<double>(), left, pose.right_centre, pose.projector_centre));
          match_sum += weight;
        } else {
          match_sum += weight;
        }
      }
      u.unweighted_bits += gain;
      u.utility_bits += weight * gain;
    }
  const size_t visible = u.rays_ending_on_surface - u.rays_occluded;
  u.mean_match = visible > 0 ? match_sum / static_cast<double>(visible) : 0.0;
  return u;
}

std::vector<ViewUtility> view_utilities(const UtilityGrid& grid, const MatchModel& model, const Camera& camera,
                                        const std::vector<SensorPose>& candidates) {
  std::vector<ViewUtility> out(candidates.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) out[i] = view_utility(grid, model, camera, candidates[i]);
  });
  return out;
}

}  // namespace binfuse::nbv
