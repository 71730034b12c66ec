// Marching cubes on the sparse grid (SPEC §8), across block borders, with a gate.
//
// A Surface adapter tells the extractor how to read a voxel:
//   bool  usable(const Voxel&)                     observed and passing the per-voxel gate
//   float sdf(const Voxel&)                        signed distance, mm (negative = behind surface)
//   bool  edge_gate(const Voxel&, const Voxel&)    extra test on both ends of a crossing edge
//   static constexpr size_t kNumAttributes; kAttributeNames[]; void attributes(const Voxel&, float*)
// A cube is triangulated only when its 8 corners are usable and every crossing edge passes the
// gate; otherwise it contributes nothing (the surface ends there instead of bending to a wrong
// place). Each vertex lives on one grid edge and is owned by the block of the edge's lower voxel,
// so vertices are welded across blocks by construction; vertices that no triangle uses are dropped.
// Output is deterministic for any thread count (blocks are processed and concatenated in sorted
// key order).
//
// Gate keys (one meshing for many gates, issue 13's train sweep). A Surface whose gate is "every
// key of both ends of a crossing edge below a threshold" may also give
//   static constexpr size_t kNumGateKeys; void gate_keys(const Voxel&, float*)
// and then extract_mesh can return, per triangle, the cube's key: per component the largest key
// of the voxels at the ends of the cube's crossing edges. Under any stricter gate of that form the
// cube is triangulated exactly when each key component is below the threshold, so the mesh of a
// stricter gate is the loose mesh's triangles that pass (with the same vertices, in the same order).
#pragma once

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/marching_cubes_table.h"
#include "binfuse/fusion/sparse_grid.h"

namespace binfuse::fusion {

struct MeshingConfig {
  bool compute_normals = true;  // area-weighted vertex normals, pointing towards free space
};

template <typename Surface>
constexpr size_t surface_gate_keys() {
  if constexpr (requires { Surface::kNumGateKeys; })
    return Surface::kNumGateKeys;
  else
    return 0;
}

// triangle_gate_keys (optional, Surfaces with gate keys only): kNumGateKeys floats per triangle of
// the returned mesh, in triangle order.
template <typename Voxel, typename Surface>
Mesh extract_mesh(const SparseGrid<Voxel>& grid, const Surface& surface, const MeshingConfig& config = {},
                  std::vector<float>* triangle_gate_keys = nullptr) {
  constexpr size_t kAttr = Surface::kNumAttributes;
  constexpr size_t kKeys = surface_gate_keys<Surface>();
  const bool want_keys = kKeys > 0 && triangle_gate_keys != nullptr;
  const int bs = grid.block_size();
  const size_t nb = grid.num_blocks();
  const float vs = grid.voxel_size();

  // Blocks in sorted key order.
  std::vector<uint32_t> order(nb);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return pack_block_index(grid.block_indices()[a]) < pack_block_index(grid.block_indices()[b]);
  });
  std::vector<uint32_t> rank(nb);
  for (uint32_t r = 0; r < nb; ++r) rank[order[r]] = r;

  // Neighbour slots in the + directions: bit 0 = +x, bit 1 = +y, bit 2 = +z.
  std::vector<std::array<uint32_t, 8>> neighbours(nb);
  tbb::parallel_for(size_t{0}, nb, [&](size_t s) {
    const BlockIndex b = grid.block_indices()[s];
    for (int n = 0; n < 8; ++n)
      neighbours[s][static_cast<size_t>(n)] =
          n == 0 ? static_cast<uint32_t>(s)
                 : grid.find_slot(b + BlockIndex(n & 1, (n >> 1) & 1, (n >> 2) & 1));
  });
  // x, y, z in [0, 2 bs): a subtraction, not a division, maps them into the neighbour.
  auto voxel_at = [&](size_t slot, int x, int y, int z) -> const Voxel* {
    const int n = (x >= bs ? 1 : 0) | (y >= bs ? 2 : 0) | (z >= bs ? 4 : 0);
    const uint32_t s = neighbours[slot][static_cast<size_t>(n)];
    if (s == BlockHashMap::kNotFound) return nullptr;
    return grid.block(s) + grid.local_index(x - (n & 1) * bs, y - ((n >> 1) & 1) * bs, z - ((n >> 2) & 1) * bs);
  };

  // Pass 1: vertices on crossing edges, owned by the edge's lower voxel.
  constexpr uint32_t kNone = 0xffffffffu;
  struct BlockVertices {
    std::vector<uint32_t> edge_vertex;  // local voxel * 3 + axis -> local vertex id (or kNone)
    std::vector<Eigen::Vector3f> positions;
    std::vector<float> attributes;      // kAttr per vertex
    std::vector<float> keys;            // kKeys per vertex (want_keys): max over the edge's two voxels
  };
  std::vector<BlockVertices> blocks(nb);
  tbb::parallel_for(size_t{0}, nb, [&](size_t s) {
    BlockVertices& out = blocks[s];
    const Voxel* data = grid.block(s);
    const VoxelIndex base = grid.block_indices()[s] * bs;
    for (int z = 0; z < bs; ++z)
      for (int y = 0; y < bs; ++y)
        for (int x = 0; x < bs; ++x) {
          const size_t local = grid.local_index(x, y, z);
          const Voxel& v = data[local];
          if (!surface.usable(v)) continue;
          const float f0 = surface.sdf(v);
          for (int axis = 0; axis < 3; ++axis) {
            const Voxel* w = voxel_at(s, x + (axis == 0), y + (axis == 1), z + (axis == 2));
            if (w == nullptr || !surface.usable(*w)) continue;
            const float f1 = surface.sdf(*w);
            if ((f0 < 0.0f) == (f1 < 0.0f) || !surface.edge_gate(v, *w)) continue;
            if (out.edge_vertex.empty()) out.edge_vertex.assign(grid.voxels_per_block() * 3, kNone);
            const float t = f0 / (f0 - f1);  // f0, f1 of opposite sign: denominator != 0
            Eigen::Vector3f p = grid.voxel_centre(base + VoxelIndex(x, y, z));
            p[axis] += t * vs;
            out.edge_vertex[local * 3 + static_cast<size_t>(axis)] = static_cast<uint32_t>(out.positions.size());
            out.positions.push_back(p);
            std::array<float, kAttr + 1> a0{}, a1{};
            surface.attributes(v, a0.data());
            surface.attributes(*w, a1.data());
            for (size_t k = 0; k < kAttr; ++k) out.attributes.push_back(a0[k] + t * (a1[k] - a0[k]));
            if constexpr (kKeys > 0) {
              if (want_keys) {
                std::array<float, kKeys> k0{}, k1{};
                surface.gate_keys(v, k0.data());
                surface.gate_keys(*w, k1.data());
                for (size_t k = 0; k < kKeys; ++k) out.keys.push_back(std::max(k0[k], k1[k]));
              }
            }
          }
        }
  });

  // Pass 2: global vertex offsets in sorted block order.
  std::vector<uint32_t> offset(nb + 1, 0);
  for (size_t r = 0; r < nb; ++r)
    offset[r + 1] = offset[r] + static_cast<uint32_t>(blocks[order[r]].positions.size());

  // Pass 3: triangles of the cubes whose lower corner lies in the block.
  const auto& table = marching_cubes_table();
  const auto& edges = cube_edges();
  std::vector<std::vector<Triangle>> block_triangles(nb);
  std::vector<std::vector<float>> block_keys(want_keys ? nb : 0);  // kKeys per triangle
  tbb::parallel_for(size_t{0}, nb, [&](size_t s) {
    // A cube's crossing edges are owned by the block or its + neighbours: with no vertex in any
    // of them, no cube of the block has a triangle (the same mesh, without visiting its voxels).
    bool any_vertex = false;
    for (const uint32_t n : neighbours[s]) any_vertex = any_vertex || (n != BlockHashMap::kNotFound && !blocks[n].positions.empty());
    if (!any_vertex) return;
    std::vector<Triangle>& tris = block_triangles[s];
    std::array<float, kKeys + 1> cube_key{};
    for (int z = 0; z < bs; ++z)
      for (int y = 0; y < bs; ++y)
        for (int x = 0; x < bs; ++x) {
          std::array<const Voxel*, 8> corner{};
          int mask = 0;
          bool complete = true;
          for (int c = 0; c < 8 && complete; ++c) {
            corner[static_cast<size_t>(c)] = voxel_at(s, x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1));
            complete = corner[static_cast<size_t>(c)] != nullptr && surface.usable(*corner[static_cast<size_t>(c)]);
            if (complete && surface.sdf(*corner[static_cast<size_t>(c)]) < 0.0f) mask |= 1 << c;
          }
          if (!complete || mask == 0 || mask == 255) continue;
          const CubeCase& cc = table[static_cast<size_t>(mask)];
          std::array<uint32_t, 12> vertex{};
          vertex.fill(kNone);
          bool gated = false;
          if (want_keys) cube_key.fill(-std::numeric_limits<float>::infinity());
          for (int e = 0; e < 12 && !gated; ++e) {
            const CubeEdge& ce = edges[static_cast<size_t>(e)];
            const bool in0 = ((mask >> ce.corner) & 1) != 0;
            const bool in1 = ((mask >> (ce.corner | (1 << ce.axis))) & 1) != 0;
            if (in0 == in1) continue;
            const int cx = x + (ce.corner & 1), cy = y + ((ce.corner >> 1) & 1), cz = z + ((ce.corner >> 2) & 1);
            const int n = (cx >= bs ? 1 : 0) | (cy >= bs ? 2 : 0) | (cz >= bs ? 4 : 0);
            const uint32_t owner = neighbours[s][static_cast<size_t>(n)];
            const BlockVertices& ob = blocks[owner];
            const uint32_t id = ob.edge_vertex.empty()
                                    ? kNone
                                    : ob.edge_vertex[grid.local_index(cx - (n & 1) * bs, cy - ((n >> 1) & 1) * bs,
                                                                      cz - ((n >> 2) & 1) * bs) * 3 + ce.axis];
            if (id == kNone) {
              gated = true;  // the gate rejected this edge: leave the cube out
            } else {
              vertex[static_cast<size_t>(e)] = offset[rank[owner]] + id;
              if (want_keys)
                for (size_t k = 0; k < kKeys; ++k) cube_key[k] = std::max(cube_key[k], ob.keys[id * kKeys + k]);
            }
          }
          if (gated) continue;
          for (uint8_t t = 0; t < cc.num_triangles; ++t) {
            tris.push_back({vertex[cc.triangles[t][0]], vertex[cc.triangles[t][1]], vertex[cc.triangles[t][2]]});
            if (want_keys) block_keys[s].insert(block_keys[s].end(), cube_key.begin(), cube_key.begin() + static_cast<ptrdiff_t>(kKeys));
          }
        }
  });

  // Pass 4: concatenate, drop unused vertices.
  Mesh mesh;
  std::vector<Eigen::Vector3f> positions(offset[nb]);
  std::vector<float> attributes(static_cast<size_t>(offset[nb]) * kAttr);
  size_t num_triangles = 0;
  for (size_t r = 0; r < nb; ++r) {
    const BlockVertices& b = blocks[order[r]];
    std::copy(b.positions.begin(), b.positions.end(), positions.begin() + offset[r]);
    std::copy(b.attributes.begin(), b.attributes.end(), attributes.begin() + static_cast<ptrdiff_t>(offset[r] * kAttr));
    num_triangles += block_triangles[order[r]].size();
  }
  mesh.triangles.reserve(num_triangles);
  for (size_t r = 0; r < nb; ++r)
    mesh.triangles.insert(mesh.triangles.end(), block_triangles[order[r]].begin(), block_triangles[order[r]].end());
  if (want_keys) {
    triangle_gate_keys->clear();
    triangle_gate_keys->reserve(num_triangles * kKeys);
    for (size_t r = 0; r < nb; ++r)
      triangle_gate_keys->insert(triangle_gate_keys->end(), block_keys[order[r]].begin(), block_keys[order[r]].end());
  }

  std::vector<uint32_t> remap(positions.size(), kNone);
  for (const Triangle& t : mesh.triangles)
    for (uint32_t i : t) remap[i] = 0;
  uint32_t used = 0;
  for (uint32_t& m : remap)
    if (m == 0) m = used++;
  mesh.vertices.resize(used);
  std::vector<std::vector<float>> attribute_columns(kAttr, std::vector<float>(used));
  for (size_t i = 0; i < positions.size(); ++i) {
    if (remap[i] == kNone) continue;
    mesh.vertices[remap[i]] = positions[i];
    for (size_t k = 0; k < kAttr; ++k) attribute_columns[k][remap[i]] = attributes[i * kAttr + k];
  }
  for (Triangle& t : mesh.triangles)
    for (uint32_t& i : t) i = remap[i];
  for (size_t k = 0; k < kAttr; ++k)
    mesh.vertex_attributes[Surface::kAttributeNames[k]] = std::move(attribute_columns[k]);
  if (config.compute_normals) mesh.compute_vertex_normals();
  return mesh;
}

}  // namespace binfuse::fusion
