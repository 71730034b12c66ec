#include "binfuse/eval/surface_metrics.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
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

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

const nlohmann::json& member(const nlohmann::json& j, const char* key, const char* what) {
  if (!j.is_object() || !j.contains(key))
    throw Error(std::string(what) + " have no '" + key + "'", std::string(what) + " JSON",
                "write them with SurfaceMetrics::to_json");
  return j[key];
}

double number_of(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

}  // namespace

nlohmann::json InstanceMetrics::to_json() const {
  return {{"label", label},
          {"object", "Object_" + std::to_string(label)},
          {"truth_samples", truth_samples},
          {"truth_samples_reached", truth_samples_reached},
          {"inliers", inliers},
          {"outliers", outliers},
          {"mean_distance_mm", number_or_null(mean_distance_mm)},
          {"completeness_pct", number_or_null(completeness_pct)}};
}

InstanceMetrics InstanceMetrics::from_json(const nlohmann::json& j) {
  constexpr const char* what = "instance metrics";
  InstanceMetrics m;
  m.label = member(j, "label", what).get<int32_t>();
  m.truth_samples = member(j, "truth_samples", what).get<size_t>();
  m.truth_samples_reached = member(j, "truth_samples_reached", what).get<size_t>();
  m.inliers = member(j, "inliers", what).get<size_t>();
  m.outliers = member(j, "outliers", what).get<size_t>();
  m.mean_distance_mm = number_of(member(j, "mean_distance_mm", what));
  m.completeness_pct = number_of(member(j, "completeness_pct", what));
  return m;
}

nlohmann::json SurfaceMetrics::to_json() const {
  auto number = number_or_null;
  nlohmann::json per_instance = nlohmann::json::array();
  for (const InstanceMetrics& m : instances) per_instance.push_back(m.to_json());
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
          {"warnings", warnings},
          {"instances", per_instance}};
}

SurfaceMetrics SurfaceMetrics::from_json(const nlohmann::json& j) {
  auto get = [&j](const char* key) -> const nlohmann::json& { return member(j, key, "surface metrics"); };
  auto number = [&](const char* key) { return number_of(get(key)); };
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
  // Absent in results written before issue 13's per-instance metrics.
  if (j.contains("instances"))
    for (const auto& i : j["instances"]) m.instances.push_back(InstanceMetrics::from_json(i));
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
  // The scene's sums and, by label, each instance's (label 0, the bin, is never evaluated).
  struct Sums {
    SurfaceSums all;
    std::vector<SurfaceSums> by_label;
    void add_vertex(const ClosestPoint& c, float inlier_mm) {
      const bool on_object = c.found && c.label > 0;
      all.add_vertex(on_object, c.distance, inlier_mm);
      if (!on_object) return;
      const auto k = static_cast<size_t>(c.label);
      if (by_label.size() <= k) by_label.resize(k + 1);
      by_label[k].add_vertex(true, c.distance, inlier_mm);
    }
    void add(const Sums& o) {
      all.add(o.all);
      if (by_label.size() < o.by_label.size()) by_label.resize(o.by_label.size());
      for (size_t k = 0; k < o.by_label.size(); ++k) by_label[k].add(o.by_label[k]);
    }
  };
  const Sums sums = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, reconstruction.vertices.size(), 1024), Sums{},
      [&](const tbb::blocked_range<size_t>& r, Sums s) {
        for (size_t i = r.begin(); i != r.end(); ++i) s.add_vertex(surface.closest(reconstruction.vertices[i]), inlier);
        return s;
      },
      [](Sums a, const Sums& b) {
        a.add(b);
        return a;
      });

  // Completeness: nearest reconstructed vertex of every truth sample (k-d tree, exact), counted by
  // the sample's label too.
  const geometry::KdTree tree(reconstruction.vertices);
  const float inlier_sq = inlier * inlier;
  int32_t top_label = 0;
  for (const int32_t l : truth.sample_labels) top_label = std::max(top_label, l);
  const size_t labels = std::max(sums.by_label.size(), static_cast<size_t>(top_label) + 1);
  struct Reached {
    std::vector<size_t> samples, reached;  // by label
  };
  const auto empty = [labels] { return Reached{std::vector<size_t>(labels, 0), std::vector<size_t>(labels, 0)}; };
  const bool labelled = truth.sample_labels.size() == truth.samples.size();
  const Reached counts = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, truth.samples.size(), 4096), empty(),
      [&](const tbb::blocked_range<size_t>& r, Reached c) {
        std::vector<geometry::Neighbour> nn;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          tree.knn(truth.samples[i], 1, nn);
          const bool hit = !nn.empty() && nn[0].sq_distance <= inlier_sq;
          const size_t k = labelled && truth.sample_labels[i] > 0 ? static_cast<size_t>(truth.sample_labels[i]) : 0;
          ++c.samples[k];
          if (hit) ++c.reached[k];
        }
        return c;
      },
      [](Reached a, const Reached& b) {
        for (size_t k = 0; k < a.samples.size(); ++k) a.samples[k] += b.samples[k], a.reached[k] += b.reached[k];
        return a;
      });
  size_t reached = 0;
  for (const size_t n : counts.reached) reached += n;
  SurfaceMetrics m = sums.all.metrics(truth.samples.size(), reached, std::move(warnings), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 1; k < labels; ++k) {
    const SurfaceSums none;
    const SurfaceSums& v = k < sums.by_label.size() ? sums.by_label[k] : none;
    if (counts.samples[k] == 0 && v.evaluated == 0) continue;
    InstanceMetrics i;
    i.label = static_cast<int32_t>(k);
    i.truth_samples = counts.samples[k];
    i.truth_samples_reached = counts.reached[k];
    i.inliers = v.inliers;
    i.outliers = v.outliers;
    i.mean_distance_mm = v.inliers > 0 ? v.distance_sum / static_cast<double>(v.inliers) : nan;
    i.completeness_pct = i.truth_samples > 0
                             ? 100.0 * static_cast<double>(i.truth_samples_reached) / static_cast<double>(i.truth_samples)
                             : nan;
    m.instances.push_back(i);
  }
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

SurfaceMetrics empty_surface_metrics(const TruthSurface& truth) {
  SurfaceMetrics m;
  m.truth_samples = truth.samples.size();
  m.mean_distance_mm = std::numeric_limits<double>::quiet_NaN();
  std::vector<size_t> samples;
  for (const int32_t l : truth.sample_labels) {
    if (l <= 0) continue;
    if (samples.size() <= static_cast<size_t>(l)) samples.resize(static_cast<size_t>(l) + 1, 0);
    ++samples[static_cast<size_t>(l)];
  }
  for (size_t k = 1; k < samples.size(); ++k) {
    if (samples[k] == 0) continue;
    InstanceMetrics i;
    i.label = static_cast<int32_t>(k);
    i.truth_samples = samples[k];
    i.mean_distance_mm = std::numeric_limits<double>::quiet_NaN();
    m.instances.push_back(i);
  }
  return m;
}

}  // namespace binfuse::eval
