#include "binfuse/fusion/marching_cubes.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {
namespace {

// Fills every voxel of the blocks covering [lo, hi] (voxel coordinates) with f(centre).
template <typename F>
void fill(SparseGrid<TsdfVoxel>& grid, const VoxelIndex& lo, const VoxelIndex& hi, F f) {
  const BlockIndex b0 = grid.block_of(lo), b1 = grid.block_of(hi);
  for (int bz = b0.z(); bz <= b1.z(); ++bz)
    for (int by = b0.y(); by <= b1.y(); ++by)
      for (int bx = b0.x(); bx <= b1.x(); ++bx) {
        const uint32_t slot = grid.allocate_block({bx, by, bz});
        TsdfVoxel* data = grid.block(slot);
        const int bs = grid.block_size();
        for (int z = 0; z < bs; ++z)
          for (int y = 0; y < bs; ++y)
            for (int x = 0; x < bs; ++x) {
              const VoxelIndex v = BlockIndex(bx, by, bz) * bs + VoxelIndex(x, y, z);
              data[grid.local_index(x, y, z)] = {f(v, grid.voxel_centre(v)), 1.0f};
            }
      }
}

struct Topology {
  size_t boundary_edges = 0;      // used by one triangle
  size_t non_manifold_edges = 0;  // used by more than two
  size_t inconsistent_edges = 0;  // two triangles traversing the edge the same way
  long euler = 0;
};

Topology topology(const Mesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> edges;  // (min, max) -> (forward, backward)
  for (const Triangle& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[static_cast<size_t>(i)], b = t[static_cast<size_t>((i + 1) % 3)];
      auto& e = edges[{std::min(a, b), std::max(a, b)}];
      (a < b ? e.first : e.second)++;
    }
  Topology top;
  for (const auto& [key, count] : edges) {
    const int uses = count.first + count.second;
    if (uses == 1) ++top.boundary_edges;
    if (uses > 2) ++top.non_manifold_edges;
    if (uses == 2 && count.first != 1) ++top.inconsistent_edges;
  }
  top.euler = static_cast<long>(mesh.num_vertices()) - static_cast<long>(edges.size()) +
              static_cast<long>(mesh.num_triangles());
  return top;
}

size_t duplicate_vertices(const Mesh& mesh) {
  std::set<std::array<float, 3>> seen;
  size_t duplicates = 0;
  for (const auto& v : mesh.vertices)
    if (!seen.insert({v.x(), v.y(), v.z()}).second) ++duplicates;
  return duplicates;
}

TEST(MarchingCubesTable, EveryCaseUsesExactlyItsCrossingEdges) {
  const auto& table = marching_cubes_table();
  const auto& edges = cube_edges();
  EXPECT_EQ(table[0].num_triangles, 0);
  EXPECT_EQ(table[255].num_triangles, 0);
  EXPECT_EQ(table[1].num_triangles, 1);  // one corner inside: one triangle
  EXPECT_EQ(table[3].num_triangles, 2);  // an edge inside: a quad
  for (int mask = 0; mask < 256; ++mask) {
    std::set<int> crossing, used;
    for (int e = 0; e < 12; ++e) {
      const int c0 = edges[static_cast<size_t>(e)].corner, c1 = c0 | (1 << edges[static_cast<size_t>(e)].axis);
      if (((mask >> c0) & 1) != ((mask >> c1) & 1)) crossing.insert(e);
    }
    for (int t = 0; t < table[static_cast<size_t>(mask)].num_triangles; ++t)
      for (uint8_t e : table[static_cast<size_t>(mask)].triangles[static_cast<size_t>(t)]) used.insert(e);
    EXPECT_EQ(used, crossing) << "case " << mask;
  }
}

TEST(MarchingCubes, SphereIsWatertightAccurateAndOutwardAcrossBlocks) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 8});
  const Eigen::Vector3f c(-3.3f, 2.1f, 0.7f);  // straddles negative and positive blocks
  const float r = 11.0f;
  fill(grid, {-20, -20, -20}, {20, 20, 20}, [&](const VoxelIndex&, const Eigen::Vector3f& p) { return (p - c).norm() - r; });
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  ASSERT_GT(mesh.num_triangles(), 1000u);
  const Topology top = topology(mesh);
  EXPECT_EQ(top.boundary_edges, 0u);
  EXPECT_EQ(top.non_manifold_edges, 0u);
  EXPECT_EQ(top.inconsistent_edges, 0u);
  EXPECT_EQ(top.euler, 2);  // a sphere
  EXPECT_EQ(duplicate_vertices(mesh), 0u);
  double max_error = 0.0;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const Eigen::Vector3f d = mesh.vertices[i] - c;
    max_error = std::max(max_error, std::abs(double(d.norm()) - r));
    EXPECT_GT(mesh.normals[i].dot(d.normalized()), 0.9f);
  }
  // Linear interpolation of an exact SDF: error well below a tenth of a voxel.
  EXPECT_LT(max_error, 0.05);
  const double area = 4.0 * M_PI * r * r;
  EXPECT_NEAR(mesh.surface_area() / area, 1.0, 0.02);
  ASSERT_EQ(mesh.vertex_attributes.count("weight"), 1u);
}

TEST(MarchingCubes, RandomFieldGivesClosedManifoldSurfaces) {
  // Random signs inside, positive on the border: every surface is closed, including the
  // ambiguous face and cube cases; any inconsistency between neighbouring cubes shows up as a
  // boundary or non-manifold edge.
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  std::map<std::array<int, 3>, float> field;
  fill(grid, {0, 0, 0}, {15, 15, 15}, [&](const VoxelIndex& v, const Eigen::Vector3f&) {
    const bool border = (v.array() <= 0).any() || (v.array() >= 15).any();
    return border ? 1.0f : value(rng);
  });
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  ASSERT_GT(mesh.num_triangles(), 500u);
  const Topology top = topology(mesh);
  EXPECT_EQ(top.boundary_edges, 0u);
  EXPECT_EQ(top.inconsistent_edges, 0u);
  EXPECT_EQ(duplicate_vertices(mesh), 0u);
}

TEST(MarchingCubes, BlockBorderPlaneHasNoCracks) {
  // A plane exactly between two rows of blocks, crossing block borders in x and y.
  SparseGrid<TsdfVoxel> grid(GridConfig{0.5, 8});
  fill(grid, {-16, -16, -8}, {15, 15, 7}, [](const VoxelIndex&, const Eigen::Vector3f& p) { return p.z() - 0.1f; });
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  for (const auto& v : mesh.vertices) EXPECT_NEAR(v.z(), 0.1f, 1e-5f);
  // The plane is covered by cubes from voxel centre -7.75 to 7.75 in x and y.
  EXPECT_NEAR(mesh.surface_area(), 15.5 * 15.5, 1e-2);
  const Topology top = topology(mesh);
  EXPECT_EQ(top.non_manifold_edges, 0u);
  EXPECT_EQ(top.inconsistent_edges, 0u);
  // Boundary edges only on the outer rim: 4 sides x 31 cube columns.
  EXPECT_EQ(top.boundary_edges, 4u * 31u);
  EXPECT_EQ(duplicate_vertices(mesh), 0u);
  for (const auto& n : mesh.normals) EXPECT_GT(n.z(), 0.99f);  // towards positive SDF
}

TEST(MarchingCubes, GateRemovesTheRejectedPart) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 8});
  fill(grid, {-16, -16, -16}, {15, 15, 15}, [](const VoxelIndex& v, const Eigen::Vector3f& p) {
    (void)v;
    return p.norm() - 10.0f;
  });
  // Voxels with x > 0 get weight 1, the others weight 5; the gate asks for weight >= 3.
  for (size_t s = 0; s < grid.num_blocks(); ++s) {
    const BlockIndex b = grid.block_indices()[s];
    for (int z = 0; z < 8; ++z)
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
          grid.block(s)[grid.local_index(x, y, z)].weight = grid.voxel_centre(b * 8 + VoxelIndex(x, y, z)).x() > 0 ? 1.0f : 5.0f;
  }
  const Mesh all = extract_mesh(grid, TsdfSurface{1.0f});
  const Mesh gated = extract_mesh(grid, TsdfSurface{3.0f});
  for (const auto& v : gated.vertices) EXPECT_LT(v.x(), 0.0f);
  EXPECT_NEAR(gated.surface_area() / all.surface_area(), 0.5, 0.05);
}

}  // namespace
}  // namespace binfuse::fusion
