#include "binfuse/fusion/gated_mesh.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "binfuse/core/error.h"
#include "binfuse/fusion/marching_cubes.h"

namespace binfuse::fusion {

std::vector<uint32_t> GatedMesh::vertices_of(size_t gate) const {
  require(gate < gates.size(), "gate " + std::to_string(gate) + " does not exist", "GatedMesh::vertices_of",
          "use a gate index below num_gates()");
  const uint64_t bit = uint64_t{1} << gate;
  std::vector<uint32_t> out;
  for (size_t i = 0; i < vertex_gates.size(); ++i)
    if ((vertex_gates[i] & bit) != 0) out.push_back(static_cast<uint32_t>(i));
  return out;
}

GatedMesh extract_gated_mesh(const SparseGrid<PsdfVoxel>& grid, const std::vector<SurfaceGate>& gates) {
  require(!gates.empty() && gates.size() <= GatedMesh::kMaxGates,
          "between 1 and 64 surface gates are needed, not " + std::to_string(gates.size()), "gates",
          "split the gates into groups of at most 64");
  for (const SurfaceGate& g : gates)
    require(std::isfinite(g.sigma_threshold_mm) && g.sigma_threshold_mm > 0.0 && g.inlier_threshold >= 0.0 &&
                g.inlier_threshold < 1.0,
            "a surface gate needs sigma_threshold_mm > 0 and inlier_threshold in [0, 1)", "gates",
            "use e.g. sigma 0.5 mm, inlier 0.3");
  // The thresholds as the surface adapter compares them (float).
  std::vector<float> sigma_thr(gates.size()), pi_thr(gates.size());
  for (size_t g = 0; g < gates.size(); ++g) {
    sigma_thr[g] = static_cast<float>(gates[g].sigma_threshold_mm);
    pi_thr[g] = static_cast<float>(gates[g].inlier_threshold);
  }
  PsdfSurface loose;
  loose.sigma_threshold_mm = *std::max_element(sigma_thr.begin(), sigma_thr.end());
  loose.inlier_threshold = *std::min_element(pi_thr.begin(), pi_thr.end());

  GatedMesh out;
  out.gates = gates;
  std::vector<float> keys;  // per triangle: max sigma, max -(a / (a + b)) over its cube's gate voxels
  out.mesh = extract_mesh(grid, loose, MeshingConfig{}, &keys);
  out.vertex_gates.assign(out.mesh.vertices.size(), 0);
  for (size_t t = 0; t < out.mesh.triangles.size(); ++t) {
    const float sigma = keys[2 * t], minus_pi = keys[2 * t + 1];
    uint64_t mask = 0;
    for (size_t g = 0; g < gates.size(); ++g)
      if (sigma < sigma_thr[g] && minus_pi < -pi_thr[g]) mask |= uint64_t{1} << g;
    for (uint32_t v : out.mesh.triangles[t]) out.vertex_gates[v] |= mask;
  }
  return out;
}

}  // namespace binfuse::fusion
