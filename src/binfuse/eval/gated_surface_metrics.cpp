#include "binfuse/eval/gated_surface_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <chrono>

#include "binfuse/core/error.h"
#include "binfuse/eval/surface_sums.h"
#include "binfuse/geometry/knn.h"

namespace binfuse::eval {

std::vector<SurfaceMetrics> evaluate_gated_surface(const fusion::GatedMesh& gated, const TruthSurface& truth,
                                                   const SurfaceMetricsConfig& config, const std::string& where) {
  const auto start = std::chrono::steady_clock::now();
  const Mesh& mesh = gated.mesh;
  const size_t ng = gated.num_gates();
  require(gated.vertex_gates.size() == mesh.vertices.size(), "the gated mesh has no gate set per vertex", where,
          "build it with fusion::extract_gated_mesh");
  const std::vector<std::string> warnings = check_surface_input(mesh, truth, config, where);

  const float inlier = static_cast<float>(config.inlier_distance_mm);
  const ClosestPointSurface& surface = *truth.surface;
  // Vertices in order, per gate in the order evaluate_surface would see that gate's vertices.
  std::vector<float> distance(mesh.vertices.size());
  std::vector<uint8_t> on_object(mesh.vertices.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.vertices.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const ClosestPoint c = surface.closest(mesh.vertices[i]);
      on_object[i] = c.found && c.label > 0 ? 1 : 0;
      distance[i] = c.distance;
    }
  });
  std::vector<SurfaceSums> sums(ng);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const uint64_t gates = gated.vertex_gates[i];
    for (size_t g = 0; g < ng; ++g)
      if ((gates >> g & 1u) != 0) sums[g].add_vertex(on_object[i] != 0, distance[i], inlier);
  }

  // Completeness: per truth sample, the gates of the vertices within the inlier distance.
  const geometry::KdTree tree(mesh.vertices);
  const float inlier_sq = inlier * inlier;
  const uint64_t all = ng == 64 ? ~uint64_t{0} : (uint64_t{1} << ng) - 1;
  using Counts = std::vector<size_t>;
  const Counts reached = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, truth.samples.size(), 4096), Counts(ng, 0),
      [&](const tbb::blocked_range<size_t>& r, Counts count) {
        std::vector<geometry::Neighbour> nn;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          // A little beyond the inlier distance, then the test evaluate_surface makes (<=).
          tree.radius(truth.samples[i], inlier * 1.001f, nn);
          uint64_t seen = 0;
          for (const auto& n : nn) {
            if (n.sq_distance > inlier_sq) break;  // sorted by distance
            seen |= gated.vertex_gates[n.index];
            if (seen == all) break;
          }
          for (size_t g = 0; g < ng; ++g) count[g] += seen >> g & 1u;
        }
        return count;
      },
      [](Counts a, const Counts& b) {
        for (size_t g = 0; g < a.size(); ++g) a[g] += b[g];
        return a;
      });

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<SurfaceMetrics> out;
  out.reserve(ng);
  for (size_t g = 0; g < ng; ++g) {
    out.push_back(sums[g].metrics(truth.samples.size(), reached[g], warnings, seconds));
    if (out.back().reconstructed_vertices == 0)
      out.back().warnings.push_back(where + ": gate " + std::to_string(g) + " keeps no vertex");
  }
  return out;
}

}  // namespace binfuse::eval
