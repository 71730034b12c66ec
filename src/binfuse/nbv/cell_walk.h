// Ray traversal of a regular lattice of cubic cells (Amanatides & Woo 1987): the cells a segment
// crosses, in order, with the ray parameters where it enters and leaves each. The utility grid's
// one traversal, used for free-space carving, candidate rays and visibility rays.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace binfuse::nbv {

// The parameters [t_in, t_out] (t_in < t_out) where origin + t dir (dir need not be unit) lies in
// box; false when it misses, or touches it only in a point.
inline bool clip_to_box(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                        double& t_in, double& t_out) {
  for (int k = 0; k < 3; ++k) {
    if (dir[k] == 0.0) {
      if (origin[k] < box.min()[k] || origin[k] > box.max()[k]) return false;
      continue;
    }
    double a = (box.min()[k] - origin[k]) / dir[k], b = (box.max()[k] - origin[k]) / dir[k];
    if (a > b) std::swap(a, b);
    t_in = std::max(t_in, a);
    t_out = std::min(t_out, b);
  }
  return t_in < t_out;
}

// Visits, in order, the cells of the lattice {cell c covers [c h, (c + 1) h)^3 in lattice-world
// coordinates} that origin + t dir crosses for t in [t0, t1]; `origin` is given in the lattice's
// world frame (subtract the lattice origin first). fn(const Eigen::Vector3i& cell, double t_enter,
// double t_exit) returns false to stop the walk.
template <class Fn>
void walk_cells(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t0, double t1, double h, Fn&& fn) {
  if (!(t1 > t0)) return;
  const Eigen::Vector3d start = origin + t0 * dir;
  Eigen::Vector3i cell;
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    cell[k] = static_cast<int>(std::floor(start[k] / h));
    if (dir[k] > 0.0) {
      step[k] = 1;
      t_delta[k] = h / dir[k];
      t_max[k] = t0 + ((cell[k] + 1) * h - start[k]) / dir[k];
    } else if (dir[k] < 0.0) {
      step[k] = -1;
      t_delta[k] = -h / dir[k];
      t_max[k] = t0 + (cell[k] * h - start[k]) / dir[k];
    } else {
      step[k] = 0;
      t_delta[k] = kInf;
      t_max[k] = kInf;
    }
  }
  double t = t0;
  for (;;) {
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    const double t_exit = std::min(t_max[axis], t1);
    if (!fn(static_cast<const Eigen::Vector3i&>(cell), t, t_exit)) return;
    if (t_max[axis] >= t1) return;
    t = t_max[axis];
    cell[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace binfuse::nbv
