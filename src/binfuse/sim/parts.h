// The seven ROBI-like parts (SPEC §9, §11), generated procedurally as closed triangle meshes with
// plausible real dimensions (mm) and materials, and any STL/OBJ/PLY model with a chosen material.
// A part carries what the rest of binfuse needs to know about it: diameter, symmetry, category,
// per-triangle materials and the convex pieces the physics collides with.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/sim/material.h"

namespace binfuse::sim {

// The paper's object categories (SPEC §9).
enum class PartCategory { large_size, complex_shape, high_gloss };
// none: ADD; discrete / continuous rotational symmetry: ADD-S (SPEC §10.2).
enum class Symmetry { none, discrete, continuous };

std::string to_string(PartCategory c);
std::string to_string(Symmetry s);

struct PartModel {
  std::string name;
  Mesh mesh;                               // object frame, mm, closed (procedural parts)
  std::vector<uint16_t> triangle_materials;  // per triangle, index into `materials`
  std::vector<Material> materials;
  // Collision shapes: each a point set whose convex hull is one piece (object frame, mm).
  std::vector<std::vector<Eigen::Vector3f>> convex_pieces;
  double diameter_mm = 0.0;  // largest distance between two vertices (SPEC §10.1)
  Symmetry symmetry = Symmetry::none;
  PartCategory category = PartCategory::high_gloss;
  int full_bin_count = 20;  // parts dropped into a "full" bin
  int low_bin_count = 5;    // parts in a "low" bin
  bool closed = true;       // false when the mesh has open or non-manifold edges

  bool uses_add_s() const { return symmetry != Symmetry::none; }
  // The material class with the largest surface share (realism statistics group by it).
  MaterialClass dominant_material_class() const;
  // Throws binfuse::Error naming the part when the mesh or the tables are inconsistent.
  void validate() const;
};

// Names of the seven procedural parts, in ROBI's order.
std::vector<std::string> part_names();
// Builds one procedural part. Throws binfuse::Error listing the names for an unknown name.
PartModel make_part(const std::string& name);

// Wraps a mesh (object frame, mm) as a part with one material: diameter from the vertices, one
// convex collision piece (the hull of all vertices), counts from the size. Warns (spdlog) and
// marks the part not closed when the mesh is not a closed manifold; it still renders.
PartModel part_from_mesh(const std::string& name, Mesh mesh, const Material& material);

// Loads a CAD model (STL, OBJ, PLY, ... in mm) as a part named after the file's stem, with one
// material (part_from_mesh). Throws binfuse::Error naming the file when it cannot be read.
PartModel load_part_model(const std::filesystem::path& file, const Material& material);

// Largest distance between two vertices (brute force over the convex-hull candidates), mm.
double mesh_diameter(const Mesh& mesh);

}  // namespace binfuse::sim
