#include "binfuse/geometry/local_surface.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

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
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - centroid;
    cov.noalias() += d * d.transpose();
  }
  cov /= static_cast<double>(points.size());
  // The iterative solver (not computeDirect): its eigenvectors stay accurate when two eigenvalues
  // are close (a round neighbourhood has lambda_u ~ lambda_v) and when lambda_n is ~0 (a plane).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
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
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d l = frame.to_local(p);
    const double su = l.x() * inv_scale, sv = l.y() * inv_scale;
    Eigen::Matrix<double, 6, 1> m;
    m << su * su, sv * sv, su * sv, su, sv, 1.0;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(m);
    rhs.noalias() += m * l.z();
  }
  Eigen::LLT<Eigen::Matrix<double, 6, 6>, Eigen::Lower> llt(normal.selfadjointView<Eigen::Lower>());
  if (llt.info() != Eigen::Success) return SurfaceFitStatus::ill_conditioned;
  const auto diag = llt.matrixLLT().diagonal().cwiseAbs2();
  if (!(diag.minCoeff() > config.min_relative_pivot * diag.maxCoeff()))
    return SurfaceFitStatus::ill_conditioned;
  const Eigen::Matrix<double, 6, 1> k = llt.solve(rhs);
  if (!k.allFinite()) return SurfaceFitStatus::ill_conditioned;
  // Back to millimetres: f = A (u/s)^2 + ... -> a = A/s^2, c = C/s^2, d = D/s, ...
  const double s2 = inv_scale * inv_scale;
  out.quadric.coefficients = {k(0) * s2, k(1) * s2, k(2) * s2, k(3) * inv_scale, k(4) * inv_scale,
                              k(5)};
  if (!offsets.empty()) {
    for (size_t i = 0; i < points.size() && i < offsets.size(); ++i) offsets[i] = out.offset(points[i]);
  }
  return SurfaceFitStatus::ok;
}

}  // namespace binfuse::geometry
