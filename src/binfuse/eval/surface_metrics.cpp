#include "binfuse/eval/surface_metrics.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "binfuse/core/error.h"
#include "binfuse/eval/surface_sums.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/io/robi.h"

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
          {"object", io::object_name(label)},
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

// The object labels (> 0) of the truth's triangles and samples, sorted, each once. Samples and
// triangles come object by object, so a label equal to the last one kept is skipped at once (a
// list of a few entries per object, not one per sample, is sorted).
std::vector<int32_t> instance_labels(const TruthSurface& truth) {
  std::vector<int32_t> labels;
  const auto keep = [&labels](int32_t l) {
    if (l > 0 && (labels.empty() || labels.back() != l)) labels.push_back(l);
  };
  for (const int32_t l : truth.sample_labels) keep(l);
  if (truth.surface)
    for (const int32_t l : truth.surface->labels()) keep(l);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  return labels;
}

InstanceMetrics instance_metrics(int32_t label, size_t samples, size_t reached, const SurfaceSums& v) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  InstanceMetrics i;
  i.label = label;
  i.truth_samples = samples;
  i.truth_samples_reached = reached;
  i.inliers = v.inliers;
  i.outliers = v.outliers;
  i.mean_distance_mm = v.inliers > 0 ? v.distance_sum / static_cast<double>(v.inliers) : nan;
  i.completeness_pct = samples > 0 ? 100.0 * static_cast<double>(reached) / static_cast<double>(samples) : nan;
  return i;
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
  // Slot 0 collects what is no instance (the bin, unlabelled samples); slot j > 0 instance
  // labels[j - 1] (dense: a label is a number in a file, Object_<k>, not a size).
  const std::vector<int32_t> labels = instance_labels(truth);
  const size_t slots = labels.size() + 1;
  const auto slot_of = [&labels](int32_t label) -> size_t {
    const auto it = std::lower_bound(labels.begin(), labels.end(), label);
    return it != labels.end() && *it == label ? static_cast<size_t>(it - labels.begin()) + 1 : 0;
  };
  struct Sums {
    SurfaceSums all;
    std::vector<SurfaceSums> by_slot;
  };
  const Sums sums = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, reconstruction.vertices.size(), 1024), Sums{{}, std::vector<SurfaceSums>(slots)},
      [&](const tbb::blocked_range<size_t>& r, Sums s) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const ClosestPoint c = surface.closest(reconstruction.vertices[i]);
          const bool on_object = c.found && c.label > 0;
          s.all.add_vertex(on_object, c.distance, inlier);
          if (on_object) s.by_slot[slot_of(c.label)].add_vertex(true, c.distance, inlier);
        }
        return s;
      },
      [](Sums a, const Sums& b) {
        a.all.add(b.all);
        for (size_t k = 0; k < a.by_slot.size(); ++k) a.by_slot[k].add(b.by_slot[k]);
        return a;
      });

  // Completeness: nearest reconstructed vertex of every truth sample (k-d tree, exact), counted by
  // the sample's instance too.
  const geometry::KdTree tree(reconstruction.vertices);
  const float inlier_sq = inlier * inlier;
  struct Reached {
    std::vector<size_t> samples, reached;  // by slot
  };
  const bool labelled = truth.sample_labels.size() == truth.samples.size();
  const Reached counts = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, truth.samples.size(), 4096),
      Reached{std::vector<size_t>(slots, 0), std::vector<size_t>(slots, 0)},
      [&](const tbb::blocked_range<size_t>& r, Reached c) {
        std::vector<geometry::Neighbour> nn;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          tree.knn(truth.samples[i], 1, nn);
          const size_t k = labelled ? slot_of(truth.sample_labels[i]) : 0;
          ++c.samples[k];
          if (!nn.empty() && nn[0].sq_distance <= inlier_sq) ++c.reached[k];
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
  for (size_t j = 0; j < labels.size(); ++j)
    if (counts.samples[j + 1] > 0 || sums.by_slot[j + 1].evaluated > 0)
      m.instances.push_back(instance_metrics(labels[j], counts.samples[j + 1], counts.reached[j + 1], sums.by_slot[j + 1]));
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

SurfaceMetrics empty_surface_metrics(const TruthSurface& truth) {
  SurfaceMetrics m;
  m.truth_samples = truth.samples.size();
  m.mean_distance_mm = std::numeric_limits<double>::quiet_NaN();
  std::map<int32_t, size_t> samples;  // one pass over the samples, not one per label
  for (const int32_t l : truth.sample_labels)
    if (l > 0) ++samples[l];
  for (const auto& [label, count] : samples) m.instances.push_back(instance_metrics(label, count, 0, SurfaceSums{}));
  return m;
}

}  // namespace binfuse::eval
