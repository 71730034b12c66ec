// One meshing of a PSDF volume for many surface gates (SPEC §8; issue 13: the train sweep meshed
// the same volume once per gate). The volume is meshed under the loosest gate that keeps what any
// of the gates keeps (the largest sigma_thr, the smallest pi_thr); each vertex then carries the set
// of gates under which extract_mesh() with that gate would keep it. The mesh of gate g is exactly
// the vertices with bit g set: the same positions in the same order (the triangles differ only by
// the cubes that g leaves out; the evaluation of SPEC §9 uses vertices only). Normals are those of
// the loose mesh.
#pragma once

#include <cstdint>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/sparse_grid.h"

namespace binfuse::fusion {

struct SurfaceGate {
  double sigma_threshold_mm = 0.5;  // sigma below, mm
  double inlier_threshold = 0.3;    // a / (a + b) above
};

struct GatedMesh {
  static constexpr size_t kMaxGates = 64;
  Mesh mesh;                          // under the loosest gate
  std::vector<SurfaceGate> gates;
  std::vector<uint64_t> vertex_gates;  // per vertex: bit g = kept under gates[g]

  size_t num_gates() const { return gates.size(); }
  // The vertex indices kept under gate g, ascending (what extract_mesh with that gate keeps).
  std::vector<uint32_t> vertices_of(size_t gate) const;
};

// Throws binfuse::Error for no gates, more than kMaxGates, or a gate with sigma_thr <= 0 or pi_thr
// outside [0, 1).
GatedMesh extract_gated_mesh(const SparseGrid<PsdfVoxel>& grid, const std::vector<SurfaceGate>& gates);

}  // namespace binfuse::fusion
