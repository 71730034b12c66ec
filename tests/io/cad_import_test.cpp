#include "binfuse/io/cad_import.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

// ASCII STL of an axis-aligned box [0,a]x[0,b]x[0,c], 12 triangles, outward normals.
void write_box_stl(const fs::path& path, float a, float b, float c) {
  const Eigen::Vector3f v[8] = {{0, 0, 0}, {a, 0, 0}, {a, b, 0}, {0, b, 0},
                                {0, 0, c}, {a, 0, c}, {a, b, c}, {0, b, c}};
  const int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                            {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::ofstream out(path);
  out << "solid box\n";
  for (const auto& f : faces) {
    const Eigen::Vector3f n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]).normalized();
    out << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int k : f) out << "   vertex " << v[k].x() << ' ' << v[k].y() << ' ' << v[k].z() << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid box\n";
}

TEST(CadImport, StlBoxIsWeldedAndClosed) {
  test::TempDir tmp;
  write_box_stl(tmp / "box.stl", 20, 10, 4);
  const Mesh m = import_cad(tmp / "box.stl");
  EXPECT_EQ(m.num_vertices(), 8u);  // 36 STL corners welded
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_NEAR(m.surface_area(), 2.0 * (20 * 10 + 20 * 4 + 10 * 4), 1e-4);
  const EdgeTopology t = edge_topology(m);
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.edges, 18u);  // Euler: V - E + F = 2
  ASSERT_EQ(m.normals.size(), 8u);
  // Vertex normals of a box point out of the box centre.
  const Eigen::Vector3f centre(10, 5, 2);
  for (size_t i = 0; i < 8; ++i) EXPECT_GT(m.normals[i].dot(m.vertices[i] - centre), 0.0f);
}

TEST(CadImport, ObjQuadsAreTriangulatedAndScaled) {
  test::TempDir tmp;
  // Unit cube from 8 vertices and 6 quads, in metres.
  std::ofstream(tmp / "cube.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\n"
                                     "v 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\n"
                                     "f 4 1 5 8\n";
  const Mesh m = import_cad(tmp / "cube.obj", CadImportOptions{1000.0});
  EXPECT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_NEAR(m.surface_area(), 6e6, 1.0);
  EXPECT_TRUE(edge_topology(m).closed());
}

TEST(CadImport, OpenSurfaceHasBoundaryEdges) {
  test::TempDir tmp;
  std::ofstream(tmp / "tri.obj") << "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 10 10 0\nf 1 2 3\nf 2 4 3\n";
  const Mesh m = import_cad(tmp / "tri.obj");
  const EdgeTopology t = edge_topology(m);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_FALSE(t.closed());
}

TEST(CadImport, BadFilesAreErrorsNamingTheFile) {
  test::TempDir tmp;
  const auto check = [&](const std::string& name) {
    try {
      import_cad(tmp / name);
      ADD_FAILURE() << "no error for " << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  check("missing.stl");
  std::ofstream(tmp / "garbage.stl") << "solid x\n facet normal garbage\n";
  check("garbage.stl");
  std::ofstream(tmp / "points.obj") << "v 0 0 0\nv 1 0 0\n";
  check("points.obj");
  EXPECT_THROW(import_cad(tmp / "garbage.stl", CadImportOptions{0.0}), Error);
}

}  // namespace
}  // namespace binfuse::io
