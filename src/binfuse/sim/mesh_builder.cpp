#include "binfuse/sim/mesh_builder.h"

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "binfuse/core/error.h"

namespace binfuse::sim {

namespace {

uint32_t add_vertex(Mesh& m, double x, double y, double z) {
  m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return static_cast<uint32_t>(m.vertices.size() - 1);
}

void add_triangle(Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  if (a == b || b == c || a == c) return;  // collapsed at a pole
  m.triangles.push_back({a, b, c});
}

}  // namespace

std::vector<Eigen::Vector2d> circle_points(double r, int n, double a0) {
  std::vector<Eigen::Vector2d> p;
  p.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = a0 + 2.0 * std::numbers::pi * i / n;
    p.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}

Mesh make_revolved(const std::vector<Eigen::Vector2d>& profile, int segments, bool closed_loop) {
  require(profile.size() >= 3 && segments >= 3, "revolved profile needs >= 3 points and segments",
          "make_revolved", "pass a longer profile");
  if (!closed_loop)
    require(profile.front().x() == 0.0 && profile.back().x() == 0.0,
            "an open revolved profile must start and end on the axis", "make_revolved",
            "start and end the profile with r = 0");
  Mesh m;
  const size_t n = profile.size();
  const auto seg = static_cast<size_t>(segments);
  // ring[i][j]: vertex of profile point i at angle j; points on the axis share one vertex.
  std::vector<std::vector<uint32_t>> ring(n, std::vector<uint32_t>(seg));
  for (size_t i = 0; i < n; ++i) {
    const double r = profile[i].x(), z = profile[i].y();
    if (r <= 0.0) {
      const uint32_t pole = add_vertex(m, 0.0, 0.0, z);
      for (size_t j = 0; j < seg; ++j) ring[i][j] = pole;
      continue;
    }
    for (size_t j = 0; j < seg; ++j) {
      const double a = 2.0 * std::numbers::pi * static_cast<double>(j) / segments;
      ring[i][j] = add_vertex(m, r * std::cos(a), r * std::sin(a), z);
    }
  }
  const size_t strips = closed_loop ? n : n - 1;
  for (size_t i = 0; i < strips; ++i) {
    const size_t i1 = (i + 1) % n;
    for (size_t j = 0; j < seg; ++j) {
      const size_t j1 = (j + 1) % seg;
      const uint32_t a = ring[i][j], b = ring[i][j1], c = ring[i1][j1], d = ring[i1][j];
      add_triangle(m, a, b, c);
      add_triangle(m, a, c, d);
    }
  }
  return m;
}

Mesh make_prism(const std::vector<Eigen::Vector2d>& outline, double z0, double z1,
                const std::vector<Eigen::Vector2d>& hole) {
  require(outline.size() >= 3, "prism outline needs >= 3 points", "make_prism", "pass a polygon");
  require(hole.empty() || hole.size() == outline.size(),
          "prism hole needs as many points as the outline", "make_prism", "resample the hole");
  Mesh m;
  const size_t k = outline.size();
  std::vector<uint32_t> ob(k), ot(k), hb(k), ht(k);
  for (size_t i = 0; i < k; ++i) {
    ob[i] = add_vertex(m, outline[i].x(), outline[i].y(), z0);
    ot[i] = add_vertex(m, outline[i].x(), outline[i].y(), z1);
  }
  if (hole.empty()) {
    const uint32_t cb = add_vertex(m, 0.0, 0.0, z0), ct = add_vertex(m, 0.0, 0.0, z1);
    for (size_t i = 0; i < k; ++i) {
      const size_t i1 = (i + 1) % k;
      add_triangle(m, ct, ot[i], ot[i1]);
      add_triangle(m, cb, ob[i1], ob[i]);
    }
  } else {
    for (size_t i = 0; i < k; ++i) {
      hb[i] = add_vertex(m, hole[i].x(), hole[i].y(), z0);
      ht[i] = add_vertex(m, hole[i].x(), hole[i].y(), z1);
    }
    for (size_t i = 0; i < k; ++i) {
      const size_t i1 = (i + 1) % k;
      add_triangle(m, ot[i], ot[i1], ht[i1]);  // top annulus, normal +z
      add_triangle(m, ot[i], ht[i1], ht[i]);
      add_triangle(m, ob[i], hb[i1], ob[i1]);  // bottom annulus, normal -z
      add_triangle(m, ob[i], hb[i], hb[i1]);
      add_triangle(m, hb[i], ht[i1], hb[i1]);  // inner wall, normal towards the axis
      add_triangle(m, hb[i], ht[i], ht[i1]);
    }
  }
  for (size_t i = 0; i < k; ++i) {  // outer wall
    const size_t i1 = (i + 1) % k;
    add_triangle(m, ob[i], ob[i1], ot[i1]);
    add_triangle(m, ob[i], ot[i1], ot[i]);
  }
  return m;
}

Mesh make_box(const Eigen::Vector3d& size) {
  const double hx = size.x() / 2, hy = size.y() / 2;
  const std::vector<Eigen::Vector2d> rect = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  Mesh m = make_prism(rect, -size.z() / 2, size.z() / 2);
  return m;
}

Mesh make_torus(double major_radius, double minor_radius, int major_segments, int minor_segments) {
  // A torus is the revolution of a circle: a closed counter-clockwise loop in the (r, z) plane.
  std::vector<Eigen::Vector2d> loop;
  for (const Eigen::Vector2d& p : circle_points(minor_radius, minor_segments, -std::numbers::pi / 2))
    loop.emplace_back(major_radius + p.x(), p.y());
  return make_revolved(loop, major_segments, true);
}

Mesh transformed(const Mesh& mesh, const Eigen::Isometry3d& transform) {
  Mesh m = mesh;
  const Eigen::Isometry3f t = transform.cast<float>();
  for (auto& v : m.vertices) v = t * v;
  for (auto& n : m.normals) n = t.linear() * n;
  return m;
}

MeshTopology mesh_topology(const Mesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const Triangle& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) ++directed[{t[static_cast<size_t>(e)], t[static_cast<size_t>((e + 1) % 3)]}];
  MeshTopology topo;
  for (const auto& [edge, count] : directed) {
    const auto opposite = directed.find({edge.second, edge.first});
    const int back = opposite == directed.end() ? 0 : opposite->second;
    if (back == 0) topo.open_edges += static_cast<size_t>(count);
    if (edge.first < edge.second && count + back > 2) ++topo.non_manifold_edges;
    if (edge.first > edge.second && back == 0 && count > 2) ++topo.non_manifold_edges;
  }
  return topo;
}

double signed_volume(const Mesh& mesh) {
  double v = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

void PartBuilder::add(const Mesh& component, uint16_t material, bool convex_piece) {
  const auto offset = static_cast<uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), component.vertices.begin(), component.vertices.end());
  for (Triangle t : component.triangles) {
    for (auto& i : t) i += offset;
    mesh.triangles.push_back(t);
    triangle_materials.push_back(material);
  }
  if (convex_piece) pieces_.push_back(component.vertices);
}

void PartBuilder::translate(const Eigen::Vector3f& offset) {
  for (auto& v : mesh.vertices) v += offset;
  for (auto& piece : pieces_)
    for (auto& v : piece) v += offset;
}

}  // namespace binfuse::sim
