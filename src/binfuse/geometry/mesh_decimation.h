// Vertex-clustering decimation (Rossignac & Borrel 1993) for showing large meshes: the vertices of
// each cubic cell of a grid merge into one (their mean position, mean normal and mean of every
// per-vertex attribute), triangles are re-indexed and the ones that collapse or repeat are dropped.
// The cell grows by `growth` until the mesh has at most `max_triangles`. Every output vertex lies
// within one cell diagonal of an input vertex; topology is not preserved (holes may close, thin
// parts may merge): a viewer's simplification, not a measurement one.
#pragma once

#include <cstddef>

#include "binfuse/core/mesh.h"

namespace binfuse::geometry {

struct DecimationConfig {
  size_t max_triangles = 200000;  // target: at most this many triangles
  double initial_cell_mm = 0.0;   // first cell size; 0 = from the area: sqrt(2 area / max_triangles)
  double growth = 1.25;           // cell size factor between tries (> 1)
  void validate() const;          // binfuse::Error naming the field on nonsense
};

struct DecimationResult {
  Mesh mesh;
  double cell_mm = 0.0;  // cell size used; 0 when the input was already small enough
  size_t input_triangles = 0;
};

// Meshes with at most max_triangles triangles come back unchanged (cell_mm = 0).
DecimationResult decimate_mesh(const Mesh& mesh, const DecimationConfig& config = {});

}  // namespace binfuse::geometry
