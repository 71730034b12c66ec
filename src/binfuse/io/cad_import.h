// CAD import (STL, OBJ, PLY, OFF, ... anything assimp reads) into one welded triangle mesh in mm.
#pragma once

#include <filesystem>

#include "binfuse/core/mesh.h"

namespace binfuse::io {

struct CadImportOptions {
  // Multiplies every coordinate (the file's unit -> mm). STL has no unit; binfuse takes it as mm.
  double scale_to_mm = 1.0;
};

// All meshes of the file with their node transforms applied, triangulated, points and lines
// dropped, vertices with bit-identical positions welded (STL stores each triangle's corners
// separately), degenerate triangles (repeated index) removed, area-weighted vertex normals.
// Throws binfuse::Error naming the file when assimp cannot read it or it has no triangles.
Mesh import_cad(const std::filesystem::path& path, const CadImportOptions& options = {});

// Number of undirected edges used by exactly one triangle / by more than two. A closed
// (watertight, manifold) mesh has both 0.
struct EdgeTopology {
  size_t boundary_edges = 0;
  size_t non_manifold_edges = 0;
  size_t edges = 0;
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
};
EdgeTopology edge_topology(const Mesh& mesh);

}  // namespace binfuse::io
