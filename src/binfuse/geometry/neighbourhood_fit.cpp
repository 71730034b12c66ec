#include "binfuse/geometry/neighbourhood_fit.h"

#include <algorithm>
#include <cmath>

#include "binfuse/core/target_clones.h"

namespace binfuse::geometry {

void NeighbourhoodSoA::resize(size_t n) {
  count = n;
  const size_t padded = (n + kLanes - 1) / kLanes * kLanes;
  for (auto* v : {&x, &y, &z, &weight}) {
    if (v->size() < padded) v->resize(padded);
    std::fill(v->begin() + static_cast<std::ptrdiff_t>(n), v->begin() + static_cast<std::ptrdiff_t>(padded), 0.0);
  }
  std::fill(weight.begin(), weight.begin() + static_cast<std::ptrdiff_t>(n), 1.0);
}

namespace {

constexpr size_t L = NeighbourhoodSoA::kLanes;

// The sums, written as independent per-lane accumulators (acc[..][l]) that GCC vectorises; the
// lanes are added in a fixed order at the end, so the result never depends on the machine or the
// thread. Compiled for AVX2 and baseline x86-64 (picked at load time); both do the same IEEE
// operations, so they agree bit for bit (core/target_clones.h).
#define BINFUSE_FIT_HOT BINFUSE_TARGET_CLONES

// sum d, sum d d^T (9 values: x y z xx xy xz yy yz zz).
BINFUSE_FIT_HOT void covariance_sums(const double* __restrict x, const double* __restrict y,
                                     const double* __restrict z, size_t padded, double* out) {
  double a[9][L] = {};
  for (size_t j = 0; j < padded; j += L)
    for (size_t l = 0; l < L; ++l) {
      const double dx = x[j + l], dy = y[j + l], dz = z[j + l];
      a[0][l] += dx;
      a[1][l] += dy;
      a[2][l] += dz;
      a[3][l] += dx * dx;
      a[4][l] += dx * dy;
      a[5][l] += dx * dz;
      a[6][l] += dy * dy;
      a[7][l] += dy * dz;
      a[8][l] += dz * dz;
    }
  for (size_t k = 0; k < 9; ++k) out[k] = (a[k][0] + a[k][1]) + (a[k][2] + a[k][3]);
}

// The 14 S and 7 H moments of QuadricMoments (s00 is the count), frame vectors as
// f = (ux uy uz vx vy vz nx ny nz), origin o (relative to the query point).
BINFUSE_FIT_HOT void quadric_sums(const double* __restrict x, const double* __restrict y,
                                  const double* __restrict z, const double* __restrict w,
                                  size_t padded, const double* f, const double* o,
                                  double inv_scale, double* out) {
  double a[21][L] = {};
  const double ux = f[0] * inv_scale, uy = f[1] * inv_scale, uz = f[2] * inv_scale;
  const double vx = f[3] * inv_scale, vy = f[4] * inv_scale, vz = f[5] * inv_scale;
  const double nx = f[6], ny = f[7], nz = f[8];
  for (size_t j = 0; j < padded; j += L)
    for (size_t l = 0; l < L; ++l) {
      const double ex = x[j + l] - o[0], ey = y[j + l] - o[1], ez = z[j + l] - o[2];
      const double wl = w[j + l];
      const double su = (ux * ex + uy * ey + uz * ez) * wl;
      const double sv = (vx * ex + vy * ey + vz * ez) * wl;
      const double h = (nx * ex + ny * ey + nz * ez) * wl;
      const double uu = su * su, vv = sv * sv, uv = su * sv;
      a[0][l] += uu * uu;
      a[1][l] += uu * uv;
      a[2][l] += uu * vv;
      a[3][l] += uv * vv;
      a[4][l] += vv * vv;
      a[5][l] += uu * su;
      a[6][l] += uu * sv;
      a[7][l] += su * vv;
      a[8][l] += vv * sv;
      a[9][l] += uu;
      a[10][l] += uv;
      a[11][l] += vv;
      a[12][l] += su;
      a[13][l] += sv;
      a[14][l] += h * uu;
      a[15][l] += h * vv;
      a[16][l] += h * uv;
      a[17][l] += h * su;
      a[18][l] += h * sv;
      a[19][l] += h;
      a[20][l] += h * h;
    }
  for (size_t k = 0; k < 21; ++k) out[k] = (a[k][0] + a[k][1]) + (a[k][2] + a[k][3]);
}

}  // namespace

NeighbourhoodFit fit_neighbourhood(const NeighbourhoodSoA& nb,
                                   const Eigen::Vector3d& viewpoint_from_query,
                                   const SurfaceFitConfig& config) {
  NeighbourhoodFit r;
  const size_t n = nb.count;
  if (n < 6) return r;  // too_few_points, as fit_local_surface
  const size_t padded = (n + L - 1) / L * L;
  double c[9];
  covariance_sums(nb.x.data(), nb.y.data(), nb.z.data(), padded, c);
  // The same centred covariance as fit_local_frame (relative to the query point instead of the
  // first neighbour: both are a few mm from every neighbour).
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Vector3d mean(c[0] * inv_n, c[1] * inv_n, c[2] * inv_n);
  Eigen::Matrix3d cov;
  cov << c[3] * inv_n - mean.x() * mean.x(), c[4] * inv_n - mean.x() * mean.y(), c[5] * inv_n - mean.x() * mean.z(),
         0.0, c[6] * inv_n - mean.y() * mean.y(), c[7] * inv_n - mean.y() * mean.z(),
         0.0, 0.0, c[8] * inv_n - mean.z() * mean.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  LocalSurface surface;
  r.status = frame_from_covariance(cov, mean, viewpoint_from_query, config, surface.frame);
  if (r.status != SurfaceFitStatus::ok) return r;
  const LocalFrame& frame = surface.frame;
  const double scale = std::sqrt(frame.variances(1) + frame.variances(2));
  const double inv_scale = 1.0 / scale;
  const double f[9] = {frame.u.x(), frame.u.y(), frame.u.z(), frame.v.x(), frame.v.y(),
                       frame.v.z(), frame.n.x(), frame.n.y(), frame.n.z()};
  const double o[3] = {mean.x(), mean.y(), mean.z()};
  double s[21];
  quadric_sums(nb.x.data(), nb.y.data(), nb.z.data(), nb.weight.data(), padded, f, o, inv_scale, s);
  const QuadricMoments moments{s[0],  s[1],  s[2],  s[3],  s[4],  s[5],  s[6],  s[7],
                               s[8],  s[9],  s[10], s[11], s[12], s[13], static_cast<double>(n),
                               s[14], s[15], s[16], s[17], s[18], s[19], s[20]};
  r.status = solve_quadric(moments, inv_scale, config, surface);
  if (r.status != SurfaceFitStatus::ok) return r;
  r.normal = frame.n;
  r.offset_mm = surface.offset(Eigen::Vector3d::Zero());  // the query point is the origin
  r.residual_sum = surface.residual_sum;
  r.residual_sum_squares = surface.residual_sum_squares;
  return r;
}

}  // namespace binfuse::geometry
