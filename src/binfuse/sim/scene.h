// A simulated bin scene (SPEC §11 "Scene"): the matte bin and the parts resting in it.
// World frame: bin floor (inside) at z = 0, bin centre at x = y = 0, z up, mm.
#pragma once

#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/core/pose.h"
#include "binfuse/sim/parts.h"

namespace binfuse::sim {

struct BinConfig {
  double inner_length_mm = 280.0;  // x
  double inner_width_mm = 190.0;   // y
  double inner_height_mm = 90.0;   // z, floor to rim
  double wall_mm = 4.0;            // wall and floor thickness
  // A matte table under the bin (top at z = -wall_mm), this wide, so that the cameras see a
  // surface around the bin as in ROBI's captures (0 = none).
  double table_size_mm = 1200.0;
  void validate() const;
};

// The bin as a closed mesh per slab (floor and four walls), matte.
Mesh make_bin_mesh(const BinConfig& bin);
// The table under the bin (a thin closed slab), or an empty mesh when table_size_mm is 0.
Mesh make_table_mesh(const BinConfig& bin);

struct SceneObject {
  int part = 0;        // index into SimScene::parts
  Pose T_world_object;  // object pose in the world
};

struct SimScene {
  BinConfig bin;
  std::vector<PartModel> parts;     // the part library (ROBI scenes hold one kind of part)
  std::vector<SceneObject> objects;  // Object_1 .. Object_N in this order (label = index + 1)
  std::string object_name() const { return parts.empty() ? std::string() : parts.front().name; }
};

}  // namespace binfuse::sim
