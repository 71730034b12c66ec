// Closest points against brute force: dense sampling of a triangle, and all triangles of a mesh.
#include "binfuse/eval/closest_point.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "binfuse/core/error.h"

namespace binfuse::eval {
namespace {

// Minimum distance from p to a dense barycentric grid of the triangle (independent of the
// Voronoi-region logic under test).
float brute_triangle_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                              const Eigen::Vector3f& c) {
  const int n = 400;
  float best = std::numeric_limits<float>::infinity();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n - i; ++j) {
      const float u = static_cast<float>(i) / n, v = static_cast<float>(j) / n;
      best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
    }
  return best;
}

TEST(ClosestPointOnTriangle, MatchesDenseSamplingInEveryRegion) {
  const Eigen::Vector3f a(0, 0, 0), b(10, 0, 0), c(2, 8, 1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-8.0f, 18.0f);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng) * 0.5f);
    const Eigen::Vector3f q = closest_point_on_triangle(p, a, b, c);
    // q is on the triangle (barycentric coordinates in [0,1]) and no farther than the grid's best.
    const float d = (q - p).norm();
    EXPECT_LE(d, brute_triangle_distance(p, a, b, c) + 1e-4f) << "p = " << p.transpose();
    EXPECT_GE(d, brute_triangle_distance(p, a, b, c) - 0.05f) << "p = " << p.transpose();
  }
}

TEST(ClosestPointOnTriangle, HandComputedCases) {
  const Eigen::Vector3f a(0, 0, 0), b(4, 0, 0), c(0, 4, 0);
  EXPECT_TRUE(closest_point_on_triangle({1, 1, 3}, a, b, c).isApprox(Eigen::Vector3f(1, 1, 0)));   // face
  EXPECT_TRUE(closest_point_on_triangle({-2, -3, 0}, a, b, c).isApprox(Eigen::Vector3f(0, 0, 0))); // vertex a
  EXPECT_TRUE(closest_point_on_triangle({2, -5, 1}, a, b, c).isApprox(Eigen::Vector3f(2, 0, 0)));  // edge ab
  EXPECT_TRUE(closest_point_on_triangle({3, 3, 0}, a, b, c).isApprox(Eigen::Vector3f(2, 2, 0)));   // edge bc
  EXPECT_TRUE(closest_point_on_triangle({9, -1, 0}, a, b, c).isApprox(Eigen::Vector3f(4, 0, 0)));  // vertex b
}

// A closed octahedron-subdivided sphere of radius r (outward triangles).
Mesh sphere_mesh(float r, int subdivisions) {
  Mesh m;
  m.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<Triangle> next;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t i, uint32_t j) {
      const auto key = std::minmax(i, j);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back(((m.vertices[i] + m.vertices[j]) * 0.5f).normalized());
      return mid[key] = static_cast<uint32_t>(m.vertices.size() - 1);
    };
    for (const auto& t : m.triangles) {
      const uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    m.triangles = next;
  }
  for (auto& v : m.vertices) v *= r;
  return m;
}

TEST(ClosestPointSurface, MatchesBruteForceOverAllTriangles) {
  Mesh m = sphere_mesh(20.0f, 3);
  std::vector<int32_t> labels(m.triangles.size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<int32_t>(i % 3);
  const Mesh copy = m;
  const ClosestPointSurface surface(std::move(m), labels);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-40.0f, 40.0f);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    float best = std::numeric_limits<float>::infinity();
    size_t best_t = 0;
    for (size_t t = 0; t < copy.triangles.size(); ++t) {
      const auto& tri = copy.triangles[t];
      const float d = (closest_point_on_triangle(p, copy.vertices[tri[0]], copy.vertices[tri[1]], copy.vertices[tri[2]]) - p).norm();
      if (d < best) best = d, best_t = t;
    }
    const ClosestPoint c = surface.closest(p);
    ASSERT_TRUE(c.found);
    EXPECT_NEAR(c.distance, best, 1e-4f);
    if (std::abs(c.distance - best) < 1e-6f && c.triangle == best_t) {
      EXPECT_EQ(c.label, labels[best_t]);
    }
    // Bounded query: nothing within a radius smaller than the true distance.
    if (best > 1.0f) {
      EXPECT_FALSE(surface.closest(p, best * 0.5f).found);
    }
  }
}

TEST(ClosestPointSurface, SignedDistanceOfAFineSphereMatchesTheAnalyticOne) {
  const ClosestPointSurface surface(sphere_mesh(20.0f, 5), std::vector<int32_t>(8 * 1024, 1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), radius(12.0f, 28.0f);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f dir = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    const float r = radius(rng);
    // The 5-times subdivided sphere deviates from the true one by < 0.02 mm (chord sagitta).
    EXPECT_NEAR(surface.signed_distance(dir * r), r - 20.0f, 0.05f) << "r = " << r;
  }
}

TEST(ClosestPointSurface, RejectsLabelsOfTheWrongLength) {
  EXPECT_THROW(ClosestPointSurface(sphere_mesh(1.0f, 0), {1, 2}), Error);
}

}  // namespace
}  // namespace binfuse::eval
