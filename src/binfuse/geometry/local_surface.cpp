#include "binfuse/geometry/local_surface.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace binfuse::geometry {

std::string to_string(SurfaceFitStatus s) {
  switch (s) {
    case SurfaceFitStatus::ok: return "ok";
    case SurfaceFitStatus::too_few_points: return "too few points";
    case SurfaceFitStatus::degenerate_frame: return "degenerate (collinear) neighbourhood";
    case SurfaceFitStatus::ill_conditioned: return "ill-conditioned quadric fit";
  }
  return "unknown";
}

SurfaceFitStatus fit_local_frame(std::span<const Eigen::Vector3d> points,
                                 const Eigen::Vector3d& viewpoint, LocalFrame& frame,
                                 const SurfaceFitConfig& config) {
  if (points.size() < 3) return SurfaceFitStatus::degenerate_frame;
  // One pass of sums relative to the first point (|d| is a few mm, so the centred covariance
  // sum dd^T / n - mean mean^T loses nothing to cancellation in double).
  const Eigen::Vector3d ref = points[0];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - ref;
    sum += d;
    xx += d.x() * d.x(); xy += d.x() * d.y(); xz += d.x() * d.z();
    yy += d.y() * d.y(); yz += d.y() * d.z(); zz += d.z() * d.z();
  }
  const double inv_n = 1.0 / static_cast<double>(points.size());
  const Eigen::Vector3d mean = sum * inv_n;
  const Eigen::Vector3d centroid = ref + mean;
  Eigen::Matrix3d cov;
  cov << xx * inv_n - mean.x() * mean.x(), xy * inv_n - mean.x() * mean.y(), xz * inv_n - mean.x() * mean.z(),
         0.0, yy * inv_n - mean.y() * mean.y(), yz * inv_n - mean.y() * mean.z(),
         0.0, 0.0, zz * inv_n - mean.z() * mean.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  return frame_from_covariance(cov, centroid, viewpoint, config, frame);
}

SurfaceFitStatus frame_from_covariance(const Eigen::Matrix3d& cov, const Eigen::Vector3d& centroid,
                                       const Eigen::Vector3d& viewpoint,
                                       const SurfaceFitConfig& config, LocalFrame& frame) {
  // Closed-form 3x3 solver (Eigen's computeDirect, on the centred covariance in double): accurate
  // for the normal whenever lambda_n is separated from lambda_v, which the planarity guard below
  // and the tests (planes in random orientations to 1e-9) check.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d lambda = solver.eigenvalues().cwiseMax(0.0);  // ascending
  if (!(lambda(2) > 0.0) || !(lambda(1) > config.min_planarity * lambda(2)))
    return SurfaceFitStatus::degenerate_frame;
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  Eigen::Vector3d u = solver.eigenvectors().col(2);
  if (n.dot(viewpoint - centroid) < 0.0) n = -n;
  const Eigen::Vector3d v = n.cross(u);  // (u, v, n) right-handed
  frame.origin = centroid;
  frame.u = u.normalized();
  frame.v = v.normalized();
  frame.n = n.normalized();
  frame.variances = lambda;
  return SurfaceFitStatus::ok;
}

SurfaceFitStatus solve_quadric(const QuadricMoments& moments, double inv_scale,
                               const SurfaceFitConfig& config, LocalSurface& out) {
  const auto& [s40, s31, s22, s13, s04, s30, s21, s12, s03, s20, s11, s02, s10, s01, s00, h20, h02,
               h11, h10, h01, h00, hh] = moments;
  Eigen::Matrix<double, 6, 6> normal;
  normal << s40, s22, s31, s30, s21, s20,
            s22, s04, s13, s12, s03, s02,
            s31, s13, s22, s21, s12, s11,
            s30, s12, s21, s20, s11, s10,
            s21, s03, s12, s11, s02, s01,
            s20, s02, s11, s10, s01, s00;
  Eigen::Matrix<double, 6, 1> rhs;
  rhs << h20, h02, h11, h10, h01, h00;
  // Cholesky factorisation in its square-root-free form A = L D L^T (L unit lower triangular),
  // written out (Eigen's general LLT costs several times more at this size). The pivots d_j are
  // those of L L^T (its L_jj^2) without the six dependent square roots on the critical path.
  // Fully unrolled (GCC unroll pragmas; the loops with bounds that depend on j stay rolled
  // otherwise, indexing stack arrays): about 6% of the whole sigma map, same operations in the
  // same order.
  double L[6][6];  // only the lower triangle (and its unit diagonal) is written and read
  double d[6], inv_d[6];  // one division per column, multiplications elsewhere
  double min_pivot = std::numeric_limits<double>::infinity(), max_pivot = 0.0;
  #pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double dj = normal(j, j);
    double ld[6];  // L_jm d_m
    #pragma GCC unroll 6
    for (int m = 0; m < j; ++m) {
      ld[m] = L[j][m] * d[m];
      dj -= L[j][m] * ld[m];
    }
    if (!(dj > 0.0)) return SurfaceFitStatus::ill_conditioned;
    min_pivot = std::min(min_pivot, dj);
    max_pivot = std::max(max_pivot, dj);
    d[j] = dj;
    inv_d[j] = 1.0 / dj;
    L[j][j] = 1.0;
    #pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double v = normal(i, j);
      #pragma GCC unroll 6
      for (int m = 0; m < j; ++m) v -= L[i][m] * ld[m];
      L[i][j] = v * inv_d[j];
    }
  }
  if (!(min_pivot > config.min_relative_pivot * max_pivot)) return SurfaceFitStatus::ill_conditioned;
  Eigen::Matrix<double, 6, 1> k;
  double w[6];
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {  // L w = rhs
    double v = rhs(i);
    #pragma GCC unroll 6
    for (int m = 0; m < i; ++m) v -= L[i][m] * w[m];
    w[i] = v;
  }
  #pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {  // D L^T k = w
    double v = w[i] * inv_d[i];
    #pragma GCC unroll 6
    for (int m = i + 1; m < 6; ++m) v -= L[m][i] * k(m);
    k(i) = v;
  }
  if (!k.allFinite()) return SurfaceFitStatus::ill_conditioned;
  // Back to millimetres: f = A (u/s)^2 + ... -> a = A/s^2, c = C/s^2, d = D/s, ...
  const double s2 = inv_scale * inv_scale;
  out.quadric.coefficients = {k(0) * s2, k(1) * s2, k(2) * s2, k(3) * inv_scale, k(4) * inv_scale,
                              k(5)};
  // Residual sums from the moments (in the scaled coordinates, where k solves normal k = rhs).
  out.residual_sum = h00 - k.dot(normal.row(5).transpose());
  out.residual_sum_squares = std::max(0.0, hh - 2.0 * k.dot(rhs) + k.dot(normal * k));
  return SurfaceFitStatus::ok;
}

SurfaceFitStatus fit_local_surface(std::span<const Eigen::Vector3d> points,
                                   const Eigen::Vector3d& viewpoint, LocalSurface& out,
                                   std::span<double> offsets, const SurfaceFitConfig& config) {
  if (points.size() < 6) return SurfaceFitStatus::too_few_points;
  const SurfaceFitStatus frame_status = fit_local_frame(points, viewpoint, out.frame, config);
  if (frame_status != SurfaceFitStatus::ok) return frame_status;
  const LocalFrame& frame = out.frame;
  // Scale u, v by the in-plane RMS radius so that the monomials are O(1): the normal matrix of raw
  // millimetres would mix entries of size r^4 and 1.
  const double scale = std::sqrt(frame.variances(1) + frame.variances(2));
  const double inv_scale = 1.0 / scale;
  // The normal matrix M^T M of the monomials m = (u^2, v^2, uv, u, v, 1) holds only the 15 moments
  // S_ij = sum u^i v^j (i + j <= 4), and M^T h the 6 moments sum h m: accumulate those.
  double s40 = 0, s31 = 0, s22 = 0, s13 = 0, s04 = 0, s30 = 0, s21 = 0, s12 = 0, s03 = 0;
  double s20 = 0, s11 = 0, s02 = 0, s10 = 0, s01 = 0;
  double h20 = 0, h02 = 0, h11 = 0, h10 = 0, h01 = 0, h00 = 0, hh = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d l = frame.to_local(p);
    const double su = l.x() * inv_scale, sv = l.y() * inv_scale, h = l.z();
    const double uu = su * su, vv = sv * sv, uv = su * sv;
    s40 += uu * uu; s31 += uu * uv; s22 += uu * vv; s13 += uv * vv; s04 += vv * vv;
    s30 += uu * su; s21 += uu * sv; s12 += su * vv; s03 += vv * sv;
    s20 += uu; s11 += uv; s02 += vv; s10 += su; s01 += sv;
    h20 += h * uu; h02 += h * vv; h11 += h * uv; h10 += h * su; h01 += h * sv; h00 += h;
    hh += h * h;
  }
  const QuadricMoments moments{s40, s31, s22, s13, s04, s30, s21, s12, s03, s20, s11, s02, s10, s01,
                               static_cast<double>(points.size()), h20, h02, h11, h10, h01, h00, hh};
  const SurfaceFitStatus quadric_status = solve_quadric(moments, inv_scale, config, out);
  if (quadric_status != SurfaceFitStatus::ok) return quadric_status;
  if (!offsets.empty()) {
    for (size_t i = 0; i < points.size() && i < offsets.size(); ++i) offsets[i] = out.offset(points[i]);
  }
  return SurfaceFitStatus::ok;
}

}  // namespace binfuse::geometry
