// Reconstruction accuracy, outliers and completeness (SPEC §9, the paper's §V-A and Table 1).
// Every reconstructed vertex is matched to its exact closest point on the ground-truth surface; it
// is evaluated when that point lies on an object (label > 0), not on the bin.
//   mean distance      mean closest-point distance of the evaluated vertices within 2 mm (inliers)
//   outlier %          evaluated vertices farther than 2 mm / ground-truth samples (the paper's
//                      definition), and also / evaluated vertices
//   completeness %     ground-truth samples with a reconstructed vertex within 2 mm / all samples
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/eval/truth_surface.h"

namespace binfuse::eval {

struct SurfaceMetricsConfig {
  double inlier_distance_mm = 2.0;  // SPEC §9
  // Warn when the reconstruction's extent differs from the truth's by more than this factor (a
  // mesh in metres against a scene in mm is 1000x off).
  double units_warning_factor = 20.0;
  void validate() const;
};

// The metrics of one object instance (truth label k = Object_k): its own truth samples, and the
// evaluated vertices whose closest truth point lies on it. Summed over the instances, the counts
// (not the percentages or means) give the scene's (SurfaceMetrics); where a part fails to be detected, these say whether its
// surface was there (issue 13 item 4).
struct InstanceMetrics {
  int32_t label = 0;
  size_t truth_samples = 0;
  size_t truth_samples_reached = 0;
  size_t inliers = 0;
  size_t outliers = 0;
  double mean_distance_mm = 0.0;  // over this instance's inliers; NaN when there are none
  double completeness_pct = 0.0;  // NaN when the instance has no truth samples (never seen)

  nlohmann::json to_json() const;  // adds "object": "Object_<label>"
  static InstanceMetrics from_json(const nlohmann::json& j);
};

struct SurfaceMetrics {
  size_t reconstructed_vertices = 0;
  size_t evaluated_vertices = 0;  // closest truth point on an object
  size_t bin_vertices = 0;        // closest truth point on the bin (not evaluated)
  size_t inliers = 0;
  size_t outliers = 0;
  size_t truth_samples = 0;
  size_t truth_samples_reached = 0;  // with a reconstructed vertex within the inlier distance
  double mean_distance_mm = 0.0;     // over inliers; NaN when there are none
  double outlier_pct = 0.0;          // outliers / truth samples * 100 (the paper's definition)
  double outlier_pct_of_vertices = 0.0;  // outliers / evaluated vertices * 100
  double completeness_pct = 0.0;
  double seconds = 0.0;
  std::vector<std::string> warnings;  // also logged
  // Per object instance, by label, for every label that has truth samples or evaluated vertices.
  // Filled by evaluate_surface and empty_surface_metrics; empty in evaluate_gated_surface's
  // per-gate metrics and in results written before issue 13.
  std::vector<InstanceMetrics> instances;

  nlohmann::json to_json() const;
  // The inverse of to_json (null numbers read back as NaN); throws binfuse::Error naming the
  // missing key.
  static SurfaceMetrics from_json(const nlohmann::json& j);
};

// Throws binfuse::Error naming `where` (the mesh file, say) when the mesh has no vertices or a
// non-finite vertex, or the truth has no samples.
// The checks of evaluate_surface (same errors) and its warnings (logged): a mesh whose extent is
// far from the truth's (wrong units).
std::vector<std::string> check_surface_input(const Mesh& reconstruction, const TruthSurface& truth,
                                             const SurfaceMetricsConfig& config, const std::string& where);

SurfaceMetrics evaluate_surface(const Mesh& reconstruction, const TruthSurface& truth,
                                const SurfaceMetricsConfig& config = {}, const std::string& where = "mesh");

// What a fusion that gave no surface scores (evaluate_surface refuses an empty mesh): no vertices,
// none of the truth's samples reached, mean distance NaN, 0 % outliers and completeness.
SurfaceMetrics empty_surface_metrics(const TruthSurface& truth);

}  // namespace binfuse::eval
