// CAD import on the T-LESS models in ../shared/data/cad/tless (binary STL, mm, 40-150 mm parts).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>
#include <fstream>
#include <iostream>

#include "binfuse/io/cad_import.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

// Triangle count from the binary STL header (uint32 little endian at byte 80): independent truth.
uint32_t stl_triangle_count(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(80);
  unsigned char b[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(b), 4);
  return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 |
         static_cast<uint32_t>(b[2]) << 16 | static_cast<uint32_t>(b[3]) << 24;
}

// Surface area summed straight from the binary STL's triangles (independent of assimp and welding).
double stl_surface_area(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(84);
  double area = 0.0;
  char record[50];
  while (in.read(record, 50)) {
    float f[12];
    std::memcpy(f, record, sizeof(f));  // normal, 3 corners (little-endian host)
    const Eigen::Vector3d a(f[3], f[4], f[5]), b(f[6], f[7], f[8]), c(f[9], f[10], f[11]);
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

TEST(RealdataTless, ModelsImportWithPlausibleSizeAndTopology) {
  BINFUSE_REQUIRE_SHARED_DATA("cad/tless");
  size_t models = 0, closed = 0;
  for (const auto& entry : fs::directory_iterator(test::shared_data() / "cad/tless")) {
    if (entry.path().extension() != ".stl") continue;
    ++models;
    const Mesh m = import_cad(entry.path());
    const std::string name = entry.path().filename().string();
    const uint32_t stl_triangles = stl_triangle_count(entry.path());
    // Welding: each vertex is shared by several triangles (a closed mesh has V ~ F / 2).
    EXPECT_LT(m.num_vertices(), m.num_triangles()) << name;
    EXPECT_GT(m.num_vertices(), 100u) << name;
    // Only degenerate triangles (repeated corners) may be dropped.
    EXPECT_LE(m.num_triangles(), stl_triangles) << name;
    EXPECT_GT(m.num_triangles(), stl_triangles * 99 / 100) << name;
    EXPECT_NEAR(m.surface_area(), stl_surface_area(entry.path()), 1e-6 * m.surface_area()) << name;
    Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& v : m.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const float extent = (hi - lo).maxCoeff();
    EXPECT_GT(extent, 30.0f) << name;   // mm, not m
    EXPECT_LT(extent, 200.0f) << name;
    const EdgeTopology t = edge_topology(m);
    if (t.closed()) ++closed;
    else std::cout << name << ": " << t.boundary_edges << " boundary and " << t.non_manifold_edges
                   << " non-manifold edges of " << t.edges << "\n";
    // Open or not, the mesh is mostly manifold: few boundary edges.
    EXPECT_LT(t.boundary_edges + t.non_manifold_edges, t.edges / 20) << name;
  }
  EXPECT_EQ(models, 23u);
  // obj_05 has 6 boundary edges, obj_07 and obj_11 a few non-manifold ones; the rest are closed.
  EXPECT_GE(closed, 20u);
  RecordProperty("closed_models", static_cast<int>(closed));
  std::cout << closed << " of " << models << " T-LESS models are closed\n";
}

}  // namespace
}  // namespace binfuse::io
