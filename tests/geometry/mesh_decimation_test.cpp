// Vertex-clustering decimation against analytic truth: a finely tessellated sphere keeps its radius
// within one cell diagonal, a linear attribute stays linear (the mean of z is the z of the mean),
// the triangle budget holds, small meshes pass unchanged, and nonsense settings are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/geometry/mesh_decimation.h"

namespace binfuse::geometry {
namespace {

// UV sphere of radius r centred at c with `rings` x `segments` quads split into triangles.
Mesh uv_sphere(float r, int rings, int segments, const Eigen::Vector3f& c = Eigen::Vector3f::Zero()) {
  Mesh m;
  const double pi = std::acos(-1.0);
  for (int i = 0; i <= rings; ++i) {
    const double th = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * pi * j / segments;
      m.vertices.push_back(c + r * Eigen::Vector3f(static_cast<float>(std::sin(th) * std::cos(ph)),
                                                   static_cast<float>(std::sin(th) * std::sin(ph)),
                                                   static_cast<float>(std::cos(th))));
    }
  }
  const auto idx = [&](int i, int j) { return static_cast<uint32_t>(i * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      if (i > 0) m.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i, j + 1)});
      if (i + 1 < rings) m.triangles.push_back({idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1)});
    }
  std::vector<float> z;
  for (const auto& v : m.vertices) z.push_back(v.z());
  m.vertex_attributes["z"] = z;
  m.compute_vertex_normals();
  return m;
}

TEST(MeshDecimation, SphereKeepsItsRadiusAndBudget) {
  const Mesh sphere = uv_sphere(50.0f, 200, 400);
  ASSERT_GT(sphere.num_triangles(), 150000u);
  DecimationConfig config;
  config.max_triangles = 5000;
  const DecimationResult r = decimate_mesh(sphere, config);
  EXPECT_EQ(r.input_triangles, sphere.num_triangles());
  EXPECT_LE(r.mesh.num_triangles(), 5000u);
  EXPECT_GT(r.mesh.num_triangles(), 1500u);  // not collapsed far below the budget
  ASSERT_GT(r.cell_mm, 0.0);
  r.mesh.validate("decimated sphere");
  const double diagonal = r.cell_mm * std::sqrt(3.0);
  for (size_t i = 0; i < r.mesh.num_vertices(); ++i) {
    const Eigen::Vector3f& v = r.mesh.vertices[i];
    // A cell's mean lies in the convex hull of its vertices: inside the sphere by at most the
    // sagitta of a chord one diagonal long, never outside.
    EXPECT_LE(v.norm(), 50.0f + 1e-3f);
    EXPECT_GE(v.norm(), 50.0 - diagonal * diagonal / 50.0 - 1e-3);
    EXPECT_NEAR(r.mesh.vertex_attributes.at("z")[i], v.z(), 1e-3f);
    EXPECT_NEAR(r.mesh.normals[i].norm(), 1.0f, 1e-4f);
    EXPECT_GT(r.mesh.normals[i].dot(v.normalized()), 0.9f);  // still outward
  }
  // Area within a few percent of 4 pi r^2.
  const double area = 4.0 * std::acos(-1.0) * 50.0 * 50.0;
  EXPECT_NEAR(r.mesh.surface_area(), area, 0.06 * area);
}

TEST(MeshDecimation, SmallMeshUnchangedAndPointSetsThinned) {
  const Mesh sphere = uv_sphere(10.0f, 10, 20);
  const DecimationResult same = decimate_mesh(sphere, {});
  EXPECT_EQ(same.cell_mm, 0.0);
  EXPECT_EQ(same.mesh.num_triangles(), sphere.num_triangles());
  EXPECT_EQ(same.mesh.num_vertices(), sphere.num_vertices());

  Mesh points = uv_sphere(30.0f, 300, 300);
  points.triangles.clear();
  DecimationConfig config;
  config.max_triangles = 2000;  // points, for a point set
  const DecimationResult thin = decimate_mesh(points, config);
  EXPECT_LE(thin.mesh.num_vertices(), 2000u);
  EXPECT_GT(thin.mesh.num_vertices(), 300u);
}

TEST(MeshDecimation, RefusesNonsense) {
  const Mesh sphere = uv_sphere(10.0f, 10, 20);
  DecimationConfig c;
  c.max_triangles = 0;
  EXPECT_THROW(decimate_mesh(sphere, c), Error);
  c = {};
  c.growth = 1.0;
  EXPECT_THROW(decimate_mesh(sphere, c), Error);
  c = {};
  c.initial_cell_mm = -1.0;
  EXPECT_THROW(decimate_mesh(sphere, c), Error);
}

}  // namespace
}  // namespace binfuse::geometry
