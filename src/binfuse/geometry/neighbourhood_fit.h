// The local-surface fit of one point's neighbourhood (SPEC §5) in structure-of-arrays form, for
// the per-pixel loop of geometric_uncertainty: the same PCA frame, quadric normal equations and
// Cholesky solve as fit_local_surface (local_surface.h, which stays the reference), with the
// neighbours' coordinates relative to the query point in separate x / y / z arrays so that the
// covariance and moment sums run over several neighbours at once (SIMD lanes). Results differ from
// the AoS path only by the order of the floating-point sums (tested to 1e-9 relative).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "binfuse/geometry/local_surface.h"

namespace binfuse::geometry {

// Neighbour coordinates (mm) relative to the query point. The arrays are padded to a multiple of
// kLanes with zeros (weight 0), which contribute nothing to any sum.
struct NeighbourhoodSoA {
  static constexpr size_t kLanes = 4;
  std::vector<double> x, y, z, weight;
  size_t count = 0;
  // Sets the number of neighbours and zeroes the padding; the first `n` entries are then written
  // by the caller (weight 1 is set here).
  void resize(size_t n);
};

struct NeighbourhoodFit {
  SurfaceFitStatus status = SurfaceFitStatus::too_few_points;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // oriented towards the viewpoint
  double offset_mm = 0.0;                             // eps of the query point
  double residual_sum = 0.0;                          // sum eps_i over the neighbours
  double residual_sum_squares = 0.0;                  // sum eps_i^2
};

// viewpoint_from_query: the viewpoint minus the query point (mm), for the normal's orientation.
NeighbourhoodFit fit_neighbourhood(const NeighbourhoodSoA& neighbours,
                                   const Eigen::Vector3d& viewpoint_from_query,
                                   const SurfaceFitConfig& config = {});

}  // namespace binfuse::geometry
