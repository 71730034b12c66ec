// Tests of geometry/local_surface: PCA frame and quadric fit against analytic surfaces.
#include "binfuse/geometry/local_surface.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace binfuse::geometry {
namespace {

// Grid points (i, j) * spacing, |(i, j)| <= radius, mapped by surface(x, y) -> 3D.
template <class Surface>
std::vector<Eigen::Vector3d> grid(double spacing, int radius, Surface surface) {
  std::vector<Eigen::Vector3d> pts;
  for (int j = -radius; j <= radius; ++j)
    for (int i = -radius; i <= radius; ++i)
      if (i * i + j * j <= radius * radius) pts.push_back(surface(i * spacing, j * spacing));
  return pts;
}

TEST(LocalSurface, PlaneInAnyOrientationIsFittedExactly) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond q(Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).normalized());
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Eigen::Vector3d t(g(rng) * 50, g(rng) * 50, 500 + g(rng) * 50);
    const auto pts = grid(0.7, 3, [&](double x, double y) { return Eigen::Vector3d(R * Eigen::Vector3d(x, y, 0) + t); });
    LocalSurface s;
    std::vector<double> eps(pts.size());
    ASSERT_EQ(fit_local_surface(pts, Eigen::Vector3d::Zero(), s, eps), SurfaceFitStatus::ok);
    const Eigen::Vector3d plane_normal = R.col(2);
    EXPECT_NEAR(std::abs(s.frame.n.dot(plane_normal)), 1.0, 1e-9);
    EXPECT_GE(s.frame.n.dot(-s.frame.origin), 0.0);  // towards the viewpoint (origin)
    EXPECT_NEAR(s.frame.u.cross(s.frame.v).dot(s.frame.n), 1.0, 1e-12);  // right-handed
    for (const double c : s.quadric.coefficients) EXPECT_NEAR(c, 0.0, 1e-9);
    for (const double e : eps) EXPECT_NEAR(e, 0.0, 1e-9);
    // A point 0.3 mm in front of the plane (towards the viewpoint) has eps = +0.3.
    const Eigen::Vector3d off = t + R * Eigen::Vector3d(0.2, -0.4, 0) + 0.3 * s.frame.n;
    EXPECT_NEAR(s.offset(off), 0.3, 1e-9);
  }
}

TEST(LocalSurface, ParaboloidCoefficientsAreRecovered) {
  // z = 500 + alpha x^2 + beta y^2 + gamma xy around its apex, seen from the origin (camera).
  // The grid is symmetric about the apex, so the PCA normal is the z axis (oriented to -z, towards
  // the camera) and heights are -(z - z_centroid): the fitted Hessian [[2a, c], [c, 2b]] must have
  // the eigenvalues of -[[2 alpha, gamma], [gamma, 2 beta]], and d = e = 0.
  const double alpha = 0.02, beta = -0.035, gamma = 0.01;
  const auto pts = grid(0.5, 4, [&](double x, double y) {
    return Eigen::Vector3d(x, y, 500 + alpha * x * x + beta * y * y + gamma * x * y);
  });
  LocalSurface s;
  std::vector<double> eps(pts.size());
  ASSERT_EQ(fit_local_surface(pts, Eigen::Vector3d::Zero(), s, eps), SurfaceFitStatus::ok);
  EXPECT_NEAR(s.frame.n.z(), -1.0, 1e-9);
  const auto& k = s.quadric.coefficients;
  Eigen::Matrix2d fitted;
  fitted << 2 * k[0], k[2], k[2], 2 * k[1];
  Eigen::Matrix2d truth;
  truth << -2 * alpha, -gamma, -gamma, -2 * beta;
  const Eigen::Vector2d ev_fit = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(fitted).eigenvalues();
  const Eigen::Vector2d ev_true = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(truth).eigenvalues();
  EXPECT_NEAR(ev_fit(0), ev_true(0), 1e-9);
  EXPECT_NEAR(ev_fit(1), ev_true(1), 1e-9);
  EXPECT_NEAR(k[3], 0.0, 1e-9);
  EXPECT_NEAR(k[4], 0.0, 1e-9);
  // f at the apex equals the apex height in the frame: -(500 - z_centroid).
  const Eigen::Vector3d apex(0, 0, 500);
  EXPECT_NEAR(s.quadric(s.frame.to_local(apex).x(), s.frame.to_local(apex).y()), s.frame.to_local(apex).z(), 1e-9);
  for (const double e : eps) EXPECT_NEAR(e, 0.0, 1e-9);
}

TEST(LocalSurface, OffsetOfALiftedPointIsItsHeight) {
  // Fit on plane points only (z = 300), then measure a point lifted by h towards the camera.
  const auto pts = grid(1.0, 3, [](double x, double y) { return Eigen::Vector3d(x, y, 300); });
  LocalSurface s;
  ASSERT_EQ(fit_local_surface(pts, Eigen::Vector3d::Zero(), s), SurfaceFitStatus::ok);
  EXPECT_NEAR(s.offset(Eigen::Vector3d(0.5, 0.5, 300 - 2.5)), 2.5, 1e-9);
  EXPECT_NEAR(s.offset(Eigen::Vector3d(0.5, 0.5, 300 + 1.5)), -1.5, 1e-9);
}

TEST(LocalSurface, HandComputedQuadricResiduals) {
  // Heights h_i = u_i^2 + noise on a 3x3 grid is hard to do by hand in a PCA frame; instead check
  // the fit against an independent least-squares solve (Eigen QR on the raw design matrix) in the
  // frame the code chose.
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.05);
  const auto pts = grid(0.8, 3, [&](double x, double y) {
    return Eigen::Vector3d(x, y, 450 + 0.01 * x * x - 0.02 * x * y + g(rng));
  });
  LocalSurface s;
  std::vector<double> eps(pts.size());
  ASSERT_EQ(fit_local_surface(pts, Eigen::Vector3d::Zero(), s, eps), SurfaceFitStatus::ok);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), 6);
  Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d l = s.frame.to_local(pts[i]);
    const auto r = static_cast<Eigen::Index>(i);
    A.row(r) << l.x() * l.x(), l.y() * l.y(), l.x() * l.y(), l.x(), l.y(), 1.0;
    b(r) = l.z();
  }
  const Eigen::VectorXd ref = A.colPivHouseholderQr().solve(b);
  for (int c = 0; c < 6; ++c) EXPECT_NEAR(s.quadric.coefficients[static_cast<size_t>(c)], ref(c), 1e-9);
  const Eigen::VectorXd res = b - A * ref;
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(eps[i], res(static_cast<Eigen::Index>(i)), 1e-9);
}

TEST(LocalSurface, DegenerateNeighbourhoodsAreRejected) {
  LocalSurface s;
  const Eigen::Vector3d vp = Eigen::Vector3d::Zero();
  // Too few points for 6 coefficients.
  std::vector<Eigen::Vector3d> five{{0, 0, 100}, {1, 0, 100}, {0, 1, 100}, {1, 1, 100}, {2, 1, 100}};
  EXPECT_EQ(fit_local_surface(five, vp, s), SurfaceFitStatus::too_few_points);
  // Collinear points: no plane.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 24; ++i) line.emplace_back(i * 0.5, i * 0.25, 300 + i * 0.1);
  EXPECT_EQ(fit_local_surface(line, vp, s), SurfaceFitStatus::degenerate_frame);
  // Coincident points.
  std::vector<Eigen::Vector3d> same(24, Eigen::Vector3d(1, 2, 300));
  EXPECT_EQ(fit_local_surface(same, vp, s), SurfaceFitStatus::degenerate_frame);
  // Two parallel lines: a plane exists, but v takes two values only, so v^2 is a combination of v
  // and 1 and the quadric system is singular.
  std::vector<Eigen::Vector3d> two_lines;
  for (int i = 0; i < 12; ++i) {
    two_lines.emplace_back(i * 1.0, 0.0, 300);
    two_lines.emplace_back(i * 1.0, 1.0, 300);
  }
  EXPECT_EQ(fit_local_surface(two_lines, vp, s), SurfaceFitStatus::ill_conditioned);
  LocalFrame frame;
  EXPECT_EQ(fit_local_frame(two_lines, vp, frame), SurfaceFitStatus::ok);
  EXPECT_NEAR(std::abs(frame.n.z()), 1.0, 1e-12);
}

}  // namespace
}  // namespace binfuse::geometry
