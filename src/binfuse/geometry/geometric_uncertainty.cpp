#include "binfuse/geometry/geometric_uncertainty.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::geometry {

std::string to_string(SigmaForm form) { return form == SigmaForm::paper ? "paper" : "centered"; }

SigmaForm sigma_form_from_string(const std::string& name, const std::string& where) {
  if (name == "centered") return SigmaForm::centered;
  if (name == "paper") return SigmaForm::paper;
  throw Error("unknown sigma form '" + name + "'", where, "use 'centered' (default) or 'paper'");
}

std::string to_string(SigmaDirection d) { return d == SigmaDirection::depth ? "depth" : "normal"; }

SigmaDirection sigma_direction_from_string(const std::string& name, const std::string& where) {
  if (name == "normal") return SigmaDirection::normal;
  if (name == "depth") return SigmaDirection::depth;
  throw Error("unknown sigma direction '" + name + "'", where,
              "use 'normal' (default, along the surface normal) or 'depth' (along the camera z axis)");
}

void GeometricUncertaintyConfig::validate(const std::string& where) const {
  require(neighbours >= 7,
          "N = " + std::to_string(neighbours) +
              " neighbours cannot support the quadric: it has 6 coefficients, so N must be >= 7 "
              "for the residuals to carry any information",
          where + ".neighbours", "use N >= 7 (the default is 24)");
  require(std::isfinite(sigma_min_mm) && sigma_min_mm > 0.0,
          "the sigma floor must be a positive number of millimetres", where + ".sigma_min_mm",
          "use e.g. 0.05");
  require(std::isfinite(max_incidence_deg) && max_incidence_deg >= 0.0 && max_incidence_deg <= 89.0,
          "max_incidence_deg must be in [0, 89]", where + ".max_incidence_deg", "use e.g. 80");
  WindowKnnConfig{neighbours, initial_window_radius_px, max_window_radius_px}.validate(where);
  // More neighbours than the largest window holds: every point would be "too few neighbours" and
  // the maps all 0 (F11: N = 100000 gave sigma for 0 of 20480 points, without a word).
  const int side = 2 * max_window_radius_px + 1;
  const size_t window = max_supported_neighbours(side, side);
  require(static_cast<size_t>(neighbours) <= window,
          fmt::format("N = {} neighbours cannot be found: the largest kNN window ({} x {} pixels, radius {} px) holds "
                      "at most {} points, so no point would get a sigma",
                      neighbours, side, side, max_window_radius_px, window),
          where + ".neighbours",
          fmt::format("use at most {} neighbours (the default is 24), or a larger window radius (at most 256 px)",
                      window));
}

size_t GeometricUncertaintyConfig::max_supported_neighbours(int width, int height) const {
  const int side = 2 * max_window_radius_px + 1;
  return static_cast<size_t>(std::max(0, std::min(side, width))) * static_cast<size_t>(std::max(0, std::min(side, height)));
}

void GeometricUncertaintyConfig::validate_for_image(int width, int height, const std::string& where) const {
  validate(where);
  const size_t most = max_supported_neighbours(width, height);
  const int side = 2 * max_window_radius_px + 1;
  require(static_cast<size_t>(neighbours) <= most,
          fmt::format("N = {} neighbours cannot be found in a {}x{} depth image: within the largest kNN window ({} x {} "
                      "pixels) a point has at most {} pixels, so no point would get a sigma",
                      neighbours, width, height, side, side, most),
          where + ".neighbours", fmt::format("use at most {} neighbours (the default is 24)", most));
}

namespace {

// sigma from a fit's sums (shared by the AoS and SoA paths): form, clamp, direction, floor.
// mean (eps_i - eps_p)^2 = (S2 - 2 eps_p S1 + n eps_p^2) / n and mean eps_i^2 - eps_p^2 with
// S1 = sum eps_i (zero up to rounding: least squares with a constant term), S2 = sum eps_i^2.
void finish_uncertainty(double count, double s1, double s2, const Eigen::Vector3d& normal,
                        const Eigen::Vector3d& ray, SigmaForm form, double sigma_min_mm,
                        SigmaDirection direction, double min_cosine, PointUncertainty& r) {
  const double e = r.offset_mm;
  double variance = form == SigmaForm::centered ? (s2 - 2.0 * e * s1) / count + e * e
                                                : s2 / count - e * e;
  r.variance_mm2 = variance;
  if (variance < 0.0) {
    r.clamped = true;
    variance = 0.0;
  }
  double sigma = std::sqrt(variance);
  const double ray_norm = ray.norm();
  if (ray_norm > 0.0) r.incidence_cosine = std::abs(normal.dot(ray)) / ray_norm;
  if (direction == SigmaDirection::depth && ray_norm > 0.0)
    sigma *= std::abs(ray.z()) / ray_norm / std::max(r.incidence_cosine, min_cosine);
  if (!(sigma >= sigma_min_mm)) {
    r.floored = true;
    sigma = sigma_min_mm;
  }
  r.sigma_mm = static_cast<float>(sigma);
}

double min_incidence_cosine(double max_incidence_deg) {
  return std::cos(max_incidence_deg * 3.14159265358979323846 / 180.0);
}

}  // namespace

PointUncertainty point_uncertainty(const Eigen::Vector3d& p,
                                   std::span<const Eigen::Vector3d> neighbours,
                                   const Eigen::Vector3d& viewpoint, SigmaForm form,
                                   double sigma_min_mm, std::span<double> offsets_scratch,
                                   SigmaDirection direction, double max_incidence_deg) {
  PointUncertainty r;
  LocalSurface surface;
  // eps_i are only written when the caller gave room for them; sigma needs only their sums.
  const std::span<double> eps =
      offsets_scratch.size() >= neighbours.size() ? offsets_scratch.subspan(0, neighbours.size())
                                                  : std::span<double>();
  r.status = fit_local_surface(neighbours, viewpoint, surface, eps);
  if (r.status != SurfaceFitStatus::ok) return r;
  r.offset_mm = surface.offset(p);
  finish_uncertainty(static_cast<double>(neighbours.size()), surface.residual_sum,
                     surface.residual_sum_squares, surface.frame.n, p - viewpoint, form,
                     sigma_min_mm, direction, min_incidence_cosine(max_incidence_deg), r);
  return r;
}

PointUncertainty point_uncertainty(const Eigen::Vector3d& p, const NeighbourhoodSoA& neighbours,
                                   const Eigen::Vector3d& viewpoint, SigmaForm form,
                                   double sigma_min_mm, SigmaDirection direction,
                                   double max_incidence_deg) {
  PointUncertainty r;
  const NeighbourhoodFit fit = fit_neighbourhood(neighbours, viewpoint - p);
  r.status = fit.status;
  if (r.status != SurfaceFitStatus::ok) return r;
  r.offset_mm = fit.offset_mm;
  finish_uncertainty(static_cast<double>(neighbours.count), fit.residual_sum,
                     fit.residual_sum_squares, fit.normal, p - viewpoint, form, sigma_min_mm,
                     direction, min_incidence_cosine(max_incidence_deg), r);
  return r;
}

namespace {

struct AtomicStats {
  std::atomic<size_t> points{0}, estimated{0}, too_few{0}, degenerate{0}, ill{0}, limited{0},
      clamped{0}, floored{0};
  void add(const GeometricUncertaintyStats& s) {
    points += s.points;
    estimated += s.estimated;
    too_few += s.too_few_neighbours;
    degenerate += s.degenerate;
    ill += s.ill_conditioned;
    limited += s.window_limited;
    clamped += s.negative_clamped;
    floored += s.floored;
  }
  GeometricUncertaintyStats get() const {
    return {points.load(),     estimated.load(), too_few.load(), degenerate.load(),
            ill.load(),        limited.load(),   clamped.load(), floored.load()};
  }
};

void count(const PointUncertainty& r, GeometricUncertaintyStats& s) {
  switch (r.status) {
    case SurfaceFitStatus::ok:
      ++s.estimated;
      s.negative_clamped += r.clamped ? 1 : 0;
      s.floored += r.floored ? 1 : 0;
      break;
    case SurfaceFitStatus::too_few_points: ++s.too_few_neighbours; break;
    case SurfaceFitStatus::degenerate_frame: ++s.degenerate; break;
    case SurfaceFitStatus::ill_conditioned: ++s.ill_conditioned; break;
  }
}

// The warm start for the pixel after `found` (speed only). A flying pixel far from every surface
// needs a window far larger than its neighbours do; inheriting its radius and d_k would make the
// next ~20 pixels scan large windows and select among hundreds of candidates. So a result whose
// window grew by more than one pixel past the warm start replaces it only when the previous pixel's
// did too (then the surface itself changed).
KnnWarmStart next_warm_start(const KnnWarmStart& warm, const WindowKnnResult& found,
                             int initial_radius_px, bool& jumped) {
  const bool jump = found.radius_px > std::max(warm.radius_px, initial_radius_px) + 1;
  const bool keep = jump && !jumped && warm.kth_sq_distance > 0.0f;
  jumped = jump;
  if (keep) return warm;
  KnnWarmStart next = KnnWarmStart::from(found);
  next.radius_px = std::max(initial_radius_px, next.radius_px - 1);
  return next;
}

}  // namespace

GeometricUncertaintyResult geometric_uncertainty(const DepthImage& depth_mm, const Camera& camera,
                                                 const GeometricUncertaintyConfig& config) {
  config.validate("geometric uncertainty config");
  return geometric_uncertainty(organised_cloud_from_depth(depth_mm, camera), config);
}

GeometricUncertaintyResult geometric_uncertainty(const OrganisedCloud& cloud,
                                                 const GeometricUncertaintyConfig& config) {
  config.validate("geometric uncertainty config");
  GeometricUncertaintyResult out;
  out.sigma_mm = FloatImage(cloud.height, cloud.width, 0.0f);
  out.offset_mm = FloatImage(cloud.height, cloud.width, 0.0f);
  const WindowKnnConfig knn{config.neighbours, config.initial_window_radius_px,
                            config.max_window_radius_px};
  const size_t n = static_cast<size_t>(config.neighbours);
  const Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  // camera centre, camera frame
  AtomicStats totals;
  tbb::parallel_for(tbb::blocked_range<int>(0, cloud.height), [&](const tbb::blocked_range<int>& rows) {
    // Scratch memory per task, reused for every pixel of its rows.
    KnnScratch scratch;
    const size_t side = 2 * static_cast<size_t>(config.max_window_radius_px) + 1;
    scratch.keys.resize(side * side + n);
    scratch.neighbours.reserve(n);
    NeighbourhoodSoA neighbours;
    neighbours.resize(n);
    GeometricUncertaintyStats local;
    for (int y = rows.begin(); y < rows.end(); ++y) {
      KnnWarmStart warm;  // speed only (see window_knn)
      bool jumped = false;
      float* sigma_row = out.sigma_mm[y];
      float* offset_row = out.offset_mm[y];
      for (int x = 0; x < cloud.width; ++x) {
        const size_t i = cloud.index(x, y);
        if (!cloud.valid[i]) continue;
        ++local.points;
        // Unsorted: the fit does not need the order, and the order is deterministic per row.
        const WindowKnnResult found = window_knn(cloud, x, y, knn, scratch, warm, false);
        warm = next_warm_start(warm, found, config.initial_window_radius_px, jumped);
        if (found.status == KnnStatus::too_few) {
          ++local.too_few_neighbours;
          continue;
        }
        // Neighbours relative to the query point, in double (float differences of nearby
        // points are exact in double).
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        for (size_t j = 0; j < n; ++j) {
          const Eigen::Vector3f& q = cloud.points[found.neighbours[j].index];
          neighbours.x[j] = static_cast<double>(q.x()) - p.x();
          neighbours.y[j] = static_cast<double>(q.y()) - p.y();
          neighbours.z[j] = static_cast<double>(q.z()) - p.z();
        }
        const PointUncertainty r = point_uncertainty(p, neighbours, viewpoint, config.form,
                                                     config.sigma_min_mm, config.direction,
                                                     config.max_incidence_deg);
        count(r, local);
        if (r.status != SurfaceFitStatus::ok) continue;
        if (found.status == KnnStatus::window_limited) ++local.window_limited;
        sigma_row[x] = r.sigma_mm;
        offset_row[x] = static_cast<float>(r.offset_mm);
      }
    }
    totals.add(local);
  });
  out.stats = totals.get();
  return out;
}

PointCloudUncertainty geometric_uncertainty(std::span<const Eigen::Vector3f> points,
                                            const Eigen::Vector3d& viewpoint,
                                            const GeometricUncertaintyConfig& config) {
  config.validate("geometric uncertainty config");
  PointCloudUncertainty out;
  out.sigma_mm.assign(points.size(), 0.0f);
  out.offset_mm.assign(points.size(), 0.0f);
  if (points.empty()) return out;
  const KdTree tree(points);
  const size_t n = static_cast<size_t>(config.neighbours);
  AtomicStats totals;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 1024), [&](const tbb::blocked_range<size_t>& range) {
    std::vector<Neighbour> found;
    found.reserve(n);
    std::vector<Eigen::Vector3d> neighbours(n);
    GeometricUncertaintyStats local;
    for (size_t i = range.begin(); i < range.end(); ++i) {
      ++local.points;
      tree.knn(points[i], config.neighbours, found);
      if (found.size() < n) {
        ++local.too_few_neighbours;
        continue;
      }
      for (size_t j = 0; j < n; ++j) neighbours[j] = points[found[j].index].cast<double>();
      const PointUncertainty r = point_uncertainty(points[i].cast<double>(), neighbours, viewpoint,
                                                   config.form, config.sigma_min_mm, {},
                                                   config.direction, config.max_incidence_deg);
      count(r, local);
      if (r.status != SurfaceFitStatus::ok) continue;
      out.sigma_mm[i] = r.sigma_mm;
      out.offset_mm[i] = static_cast<float>(r.offset_mm);
    }
    totals.add(local);
  });
  out.stats = totals.get();
  return out;
}

}  // namespace binfuse::geometry
