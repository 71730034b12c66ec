// The surface metrics of SPEC §9 for every gate of a GatedMesh at once (issue 13's train sweep):
// each vertex is matched to the truth once and each truth sample searched once, and result g
// equals evaluate_surface() on the mesh that gate g gives (the same counts; sums over the same
// distances). Completeness: a truth sample is reached under gate g when a vertex kept by g lies
// within the inlier distance, so one radius search per sample gives it for all gates.
#pragma once

#include <string>
#include <vector>

#include "binfuse/eval/surface_metrics.h"
#include "binfuse/fusion/gated_mesh.h"

namespace binfuse::eval {

// One SurfaceMetrics per gate, in gate order; a gate that keeps no vertex gives mean distance NaN,
// no vertices and a warning. The units check and `seconds` are those of the whole loose mesh.
// Throws binfuse::Error naming `where` as evaluate_surface does (empty loose mesh, non-finite
// vertex, truth without samples).
std::vector<SurfaceMetrics> evaluate_gated_surface(const fusion::GatedMesh& gated, const TruthSurface& truth,
                                                   const SurfaceMetricsConfig& config = {},
                                                   const std::string& where = "mesh");

}  // namespace binfuse::eval
