#include "binfuse/eval/surface_metrics.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/eval/surface_sums.h"
#include "binfuse/geometry/knn.h"

namespace binfuse::eval {

void SurfaceMetricsConfig::validate() const {
  require(std::isfinite(inlier_distance_mm) && inlier_distance_mm > 0.0,
          "the inlier distance must be a positive number of mm", "inlier_distance_mm", "use 2 (SPEC §9)");
  require(std::isfinite(units_warning_factor) && units_warning_factor > 1.0, "the units warning factor must be > 1",
          "units_warning_factor", "use 20");
}

nlohmann::json SurfaceMetrics::to_json() const {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"mean_distance_mm", number(mean_distance_mm)},
          {"outlier_pct", number(outlier_pct)},
          {"outlier_pct_of_vertices", number(outlier_pct_of_vertices)},
          {"completeness_pct", number(completeness_pct)},
          {"reconstructed_vertices", reconstructed_vertices},
          {"evaluated_vertices", evaluated_vertices},
          {"bin_vertices", bin_vertices},
          {"inliers", inliers},
          {"outliers", outliers},
          {"truth_samples", truth_samples},
          {"truth_samples_reached", truth_samples_reached},
          {"seconds", seconds},
          {"warnings", warnings}};
}

SurfaceMetrics SurfaceMetrics::from_json(const nlohmann::json& j) {
  auto get = [&j](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key))
      throw Error(std::string("surface metrics have no '") + key + "'", "surface metrics JSON",
                  "write them with SurfaceMetrics::to_json");
    return j[key];
  };
  auto number = [&](const char* key) {
    const auto& v = get(key);
    return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
  };
  SurfaceMetrics m;
  m.mean_distance_mm = number("mean_distance_mm");
  m.outlier_pct = number("outlier_pct");
  m.outlier_pct_of_vertices = number("outlier_pct_of_vertices");
  m.completeness_pct = number("completeness_pct");
  m.reconstructed_vertices = get("reconstructed_vertices").get<size_t>();
  m.evaluated_vertices = get("evaluated_vertices").get<size_t>();
  m.bin_vertices = get("bin_vertices").get<size_t>();
  m.inliers = get("inliers").get<size_t>();
  m.outliers = get("outliers").get<size_t>();
  m.truth_samples = get("truth_samples").get<size_t>();
  m.truth_samples_reached = get("truth_samples_reached").get<size_t>();
  m.seconds = number("seconds");
  m.warnings = get("warnings").get<std::vector<std::string>>();
  return m;
}

namespace {

double extent(const std::vector<Eigen::Vector3f>& points) {
  Eigen::AlignedBox3f box;
  for (const auto& p : points) box.extend(p);
  return box.isEmpty() ? 0.0 : static_cast<double>(box.diagonal().norm());
}

}  // namespace

std::vector<std::string> check_surface_input(const Mesh& reconstruction, const TruthSurface& truth,
                                             const SurfaceMetricsConfig& config, const std::string& where) {
  config.validate();
  require(!reconstruction.vertices.empty(), "the mesh has no vertices", where,
          "check that fusion produced a surface (thresholds, views)");
  for (size_t i = 0; i < reconstruction.vertices.size(); ++i)
    if (!reconstruction.vertices[i].allFinite())  // the message is built only for a bad vertex
      throw Error("vertex " + std::to_string(i) + " is not finite (NaN or inf)", where,
                  "remove non-finite vertices before evaluating");
  require(truth.surface != nullptr && !truth.samples.empty(), "the ground truth has no object surface samples",
          truth.source, "check that the evaluated views see objects");
  std::vector<std::string> warnings;
  const double mesh_extent = extent(reconstruction.vertices);
  if (truth.object_extent_mm > 0.0 && mesh_extent > 0.0) {
    const double ratio = mesh_extent / truth.object_extent_mm;
    if (ratio > config.units_warning_factor || ratio < 1.0 / config.units_warning_factor) {
      warnings.push_back(fmt::format(
          "{}: its extent ({:.4g}) is {:.3g}x that of the ground-truth objects ({:.4g} mm); is it in the wrong "
          "units (binfuse works in mm)?",
          where, mesh_extent, ratio, truth.object_extent_mm));
      spdlog::warn("{}", warnings.back());
    }
  }
  return warnings;
}

SurfaceMetrics evaluate_surface(const Mesh& reconstruction, const TruthSurface& truth,
                                const SurfaceMetricsConfig& config, const std::string& where) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> warnings = check_surface_input(reconstruction, truth, config, where);

  const float inlier = static_cast<float>(config.inlier_distance_mm);
  const ClosestPointSurface& surface = *truth.surface;
  const SurfaceSums sums = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, reconstruction.vertices.size(), 1024), SurfaceSums{},
      [&](const tbb::blocked_range<size_t>& r, SurfaceSums s) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const ClosestPoint c = surface.closest(reconstruction.vertices[i]);
          s.add_vertex(c.found && c.label > 0, c.distance, inlier);
        }
        return s;
      },
      [](SurfaceSums a, const SurfaceSums& b) {
        a.add(b);
        return a;
      });

  // Completeness: nearest reconstructed vertex of every truth sample (k-d tree, exact).
  const geometry::KdTree tree(reconstruction.vertices);
  const float inlier_sq = inlier * inlier;
  const size_t reached = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, truth.samples.size(), 4096), size_t{0},
      [&](const tbb::blocked_range<size_t>& r, size_t count) {
        std::vector<geometry::Neighbour> nn;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          tree.knn(truth.samples[i], 1, nn);
          if (!nn.empty() && nn[0].sq_distance <= inlier_sq) ++count;
        }
        return count;
      },
      [](size_t a, size_t b) { return a + b; });
  return sums.metrics(truth.samples.size(), reached, std::move(warnings),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

SurfaceMetrics empty_surface_metrics(const TruthSurface& truth) {
  SurfaceMetrics m;
  m.truth_samples = truth.samples.size();
  m.mean_distance_mm = std::numeric_limits<double>::quiet_NaN();
  return m;
}

}  // namespace binfuse::eval
