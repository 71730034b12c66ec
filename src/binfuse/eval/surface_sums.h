// The counts behind SurfaceMetrics (SPEC §9) and how one reconstructed vertex adds to them: the
// inner loop that evaluate_surface (one set of sums) and evaluate_gated_surface (one per gate)
// share, so that gate g of the gated evaluation counts exactly what the ungated one counts on the
// mesh of that gate.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "binfuse/eval/surface_metrics.h"

namespace binfuse::eval {

struct SurfaceSums {
  size_t evaluated = 0, bin = 0, inliers = 0, outliers = 0;
  double distance_sum = 0.0;  // over inliers, mm

  // A vertex whose closest truth point lies `distance` mm away, on an object (on_object) or on
  // the bin (not evaluated).
  void add_vertex(bool on_object, float distance, float inlier_distance_mm) {
    if (!on_object) {
      ++bin;
      return;
    }
    ++evaluated;
    if (distance <= inlier_distance_mm) {
      ++inliers;
      distance_sum += distance;
    } else {
      ++outliers;
    }
  }
  void add(const SurfaceSums& o) {
    evaluated += o.evaluated, bin += o.bin, inliers += o.inliers, outliers += o.outliers;
    distance_sum += o.distance_sum;
  }

  // The metrics of these vertices against `truth_samples` samples (> 0), `reached` of them with a
  // vertex within the inlier distance.
  SurfaceMetrics metrics(size_t truth_samples, size_t reached, std::vector<std::string> warnings,
                         double seconds) const {
    SurfaceMetrics m;
    m.reconstructed_vertices = evaluated + bin;
    m.evaluated_vertices = evaluated;
    m.bin_vertices = bin;
    m.inliers = inliers;
    m.outliers = outliers;
    m.truth_samples = truth_samples;
    m.truth_samples_reached = reached;
    m.mean_distance_mm = inliers > 0 ? distance_sum / static_cast<double>(inliers)
                                     : std::numeric_limits<double>::quiet_NaN();
    m.outlier_pct = 100.0 * static_cast<double>(outliers) / static_cast<double>(truth_samples);
    m.outlier_pct_of_vertices =
        evaluated > 0 ? 100.0 * static_cast<double>(outliers) / static_cast<double>(evaluated) : 0.0;
    m.completeness_pct = 100.0 * static_cast<double>(reached) / static_cast<double>(truth_samples);
    m.seconds = seconds;
    m.warnings = std::move(warnings);
    return m;
  }
};

}  // namespace binfuse::eval
