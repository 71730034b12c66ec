// Local surface of a point's neighbourhood (SPEC §5, paper §III-B, after Rusu et al. 2008):
// a PCA frame (u, v, n) over the neighbours, origin at their centroid, and the least-squares
// quadric f(u, v) = a u^2 + b v^2 + c uv + d u + e v + f fitted to their heights n. The offset of a
// point from the surface is eps = n_p - f(u_p, v_p).
//
// Choices the paper leaves open (written down in docs/geometric-uncertainty.md):
//  - n is oriented towards a viewpoint (the camera centre for a depth map), so eps > 0 means "in
//    front of the surface, towards the camera"; (u, v, n) is right-handed.
//  - The quadric is solved by the 6x6 normal equations in coordinates scaled by the neighbourhood's
//    in-plane RMS radius (so the matrix entries are O(1)), with a Cholesky (L L^T) factorisation;
//    its conditioning guard rejects a fit whose smallest pivot (L_jj^2) is below min_relative_pivot times
//    the largest (points on a line or on two lines, where u^2 or v^2 is a combination of the
//    other monomials).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace binfuse::geometry {

struct LocalFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // centroid of the neighbours (mm)
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();      // largest-variance direction
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();      // second
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();      // smallest-variance direction (the normal)
  // Variances (mm^2) of the neighbours along n, v, u (ascending eigenvalues of the covariance).
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();

  // (u, v, height) of a point in this frame.
  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    return {u.dot(d), v.dot(d), n.dot(d)};
  }
};

// f(u, v) = a u^2 + b v^2 + c uv + d u + e v + f (u, v, f in mm; a, b, c in 1/mm; d, e unitless).
struct Quadric {
  std::array<double, 6> coefficients{};  // a, b, c, d, e, f
  double operator()(double u, double v) const {
    const auto& k = coefficients;
    return k[0] * u * u + k[1] * v * v + k[2] * u * v + k[3] * u + k[4] * v + k[5];
  }
};

struct LocalSurface {
  LocalFrame frame;
  Quadric quadric;
  // Over the fitted points: sum of eps_i and of eps_i^2 (mm, mm^2), from the normal equations'
  // moments (sum eps^2 = sum h^2 - 2 k.b + k.A k), so no second pass over the points is needed.
  double residual_sum = 0.0;
  double residual_sum_squares = 0.0;
  // SPEC §5: eps = n_p - f(u_p, v_p), signed, mm (> 0: on the viewpoint's side of the surface).
  double offset(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d l = frame.to_local(p);
    return l.z() - quadric(l.x(), l.y());
  }
};

enum class SurfaceFitStatus : uint8_t {
  ok,
  too_few_points,    // fewer than 6 points: the quadric has 6 coefficients
  degenerate_frame,  // coincident or collinear points: no plane, PCA frame undefined
  ill_conditioned,   // the 6x6 normal equations failed the conditioning guard
};
std::string to_string(SurfaceFitStatus);

struct SurfaceFitConfig {
  // Frame guard: variance along v must exceed this fraction of the variance along u. 1e-6 (an
  // in-plane aspect ratio of 1000:1) sits well above the ~1e-8 relative error that the closed-form
  // 3x3 eigensolver has on the double root of collinear points.
  double min_planarity = 1e-6;
  // Quadric guard: smallest / largest Cholesky pivot (squared diagonal) of the scaled system.
  double min_relative_pivot = 1e-10;
};

// The moments of the quadric's normal equations over a neighbourhood, in local coordinates scaled
// by 1 / scale (su = u / scale, sv = v / scale, h the height in mm): S_ij = sum su^i sv^j,
// H_ij = sum h su^i sv^j, hh = sum h^2. Both fit paths (fit_local_surface over AoS points and
// the structure-of-arrays kernel of neighbourhood_fit.h) accumulate these and share the solve.
struct QuadricMoments {
  double s40 = 0, s31 = 0, s22 = 0, s13 = 0, s04 = 0, s30 = 0, s21 = 0, s12 = 0, s03 = 0;
  double s20 = 0, s11 = 0, s02 = 0, s10 = 0, s01 = 0, s00 = 0;
  double h20 = 0, h02 = 0, h11 = 0, h10 = 0, h01 = 0, h00 = 0, hh = 0;
};
// Solves the 6x6 normal equations (Cholesky with the conditioning guard) and fills out.quadric
// (millimetres) and the residual sums. out.frame is not touched.
SurfaceFitStatus solve_quadric(const QuadricMoments& m, double inv_scale,
                               const SurfaceFitConfig& config, LocalSurface& out);
// PCA frame from the neighbours' covariance (mm^2) and centroid, n oriented towards viewpoint;
// the guard and orientation of fit_local_frame.
SurfaceFitStatus frame_from_covariance(const Eigen::Matrix3d& covariance,
                                       const Eigen::Vector3d& centroid,
                                       const Eigen::Vector3d& viewpoint,
                                       const SurfaceFitConfig& config, LocalFrame& frame);

// PCA frame of points; n oriented so that n . (viewpoint - origin) >= 0. Returns
// degenerate_frame for fewer than 3 points or (nearly) collinear / coincident points.
SurfaceFitStatus fit_local_frame(std::span<const Eigen::Vector3d> points,
                                 const Eigen::Vector3d& viewpoint, LocalFrame& frame,
                                 const SurfaceFitConfig& config = {});

// Frame and quadric over points. When offsets is not empty (it must then have points.size()
// entries), it receives each point's eps. `out` is only meaningful when the status is ok.
SurfaceFitStatus fit_local_surface(std::span<const Eigen::Vector3d> points,
                                   const Eigen::Vector3d& viewpoint, LocalSurface& out,
                                   std::span<double> offsets = {},
                                   const SurfaceFitConfig& config = {});

}  // namespace binfuse::geometry
