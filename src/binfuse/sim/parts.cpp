#include "binfuse/sim/parts.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {

namespace {

constexpr double kPi = std::numbers::pi;
using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

Isometry3d translation(double x, double y, double z) {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(x, y, z);
  return t;
}

Isometry3d rotation(const Vector3d& axis, double angle_rad) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return t;
}

// Thread-like ridges on a revolved profile between z0 and z1 (crest and root radius, pitch).
void add_thread(std::vector<Vector2d>& profile, double z0, double z1, double r_crest, double r_root,
                double pitch) {
  for (double z = z0; z + pitch <= z1 + 1e-9; z += pitch) {
    profile.emplace_back(r_crest, z + 0.15 * pitch);
    profile.emplace_back(r_root, z + 0.5 * pitch);
    profile.emplace_back(r_crest, z + 0.85 * pitch);
  }
}

PartModel describe(const std::string& name, Symmetry symmetry, PartCategory category, int full,
                   int low) {
  PartModel part;
  part.name = name;
  part.symmetry = symmetry;
  part.category = category;
  part.full_bin_count = full;
  part.low_bin_count = low;
  return part;
}

PartModel finish(PartModel part, PartBuilder& builder) {
  part.mesh = std::move(builder.mesh);
  part.triangle_materials = std::move(builder.triangle_materials);
  part.convex_pieces = builder.convex_pieces();
  part.mesh.compute_vertex_normals();
  part.diameter_mm = mesh_diameter(part.mesh);
  part.closed = true;
  return part;
}

// Z-shaped bent sheet-metal bracket, 2 mm steel, 40 mm wide, about 120 mm long (Large Size).
PartModel zigzag() {
  PartModel part = describe("Zigzag", Symmetry::discrete, PartCategory::large_size, 9, 3);
  part.materials = {material_preset("sheet_steel")};
  PartBuilder b;
  const double thickness = 2.0, width = 40.0;
  // Centre line of the sheet in the x-z plane: flat, 45 degree web, flat (C2 symmetric about the
  // y axis through the web's centre).
  const std::vector<Vector2d> line = {{-60, -14}, {-22, -14}, {22, 14}, {60, 14}};
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Vector2d d = line[i + 1] - line[i];
    const double len = d.norm() + (i == 1 ? thickness * 0.4 : 0.0);  // web overlaps the bends
    Isometry3d pose = translation(0.5 * (line[i].x() + line[i + 1].x()), 0.0,
                                  0.5 * (line[i].y() + line[i + 1].y()));
    pose = pose * rotation(Vector3d::UnitY(), -std::atan2(d.y(), d.x()));
    b.add(transformed(make_box({len, width, thickness}), pose), 0);
  }
  return finish(part, b);
}

// M8x40 socket head cap screw, chrome plated (High Gloss, rotationally symmetric).
PartModel chrome_screw() {
  PartModel part = describe("Chrome_screw", Symmetry::continuous, PartCategory::high_gloss, 30, 6);
  part.materials = {material_preset("chrome")};
  std::vector<Vector2d> p = {{0, 0}, {3.4, 0}, {4.0, 0.6}};
  add_thread(p, 0.6, 28.0, 4.0, 3.35, 1.25);
  p.insert(p.end(), {{3.9, 28.5}, {3.9, 40.0}, {6.2, 40.0}, {6.5, 40.3}, {6.5, 47.5},
                     {6.0, 48.0}, {3.3, 48.0}, {3.0, 47.6}, {0, 44.0}});  // conical socket recess
  PartBuilder b;
  b.add(make_revolved(p, 64), 0, false);
  b.add_convex_piece(make_revolved({{0, 0}, {4, 0}, {4, 40}, {0, 40}}, 16).vertices);
  b.add_convex_piece(make_revolved({{0, 40}, {6.5, 40}, {6.5, 48}, {0, 48}}, 16).vertices);
  b.translate({0.0f, 0.0f, -24.0f});  // origin near the centre of mass
  return finish(part, b);
}

// Spur gear, 20 teeth, module 2 (outer diameter 44 mm), 10 mm wide, 10 mm bore, polished steel.
PartModel gear() {
  PartModel part = describe("Gear", Symmetry::discrete, PartCategory::high_gloss, 18, 5);
  part.materials = {material_preset("polished_steel")};
  const int teeth = 20, per_tooth = 12;
  const double r_tip = 22.0, r_root = 17.5;
  std::vector<Vector2d> outline, hole;
  for (int t = 0; t < teeth; ++t)
    for (int k = 0; k < per_tooth; ++k) {
      // Tooth profile over one pitch: root land, rising flank, tip land, falling flank
      // (trapezoidal approximation of the involute).
      const double u = static_cast<double>(k) / per_tooth;
      double r;
      if (u < 0.25) r = r_root;
      else if (u < 0.42) r = r_root + (r_tip - r_root) * (u - 0.25) / 0.17;
      else if (u < 0.67) r = r_tip;
      else if (u < 0.84) r = r_tip - (r_tip - r_root) * (u - 0.67) / 0.17;
      else r = r_root;
      const double a = 2 * kPi * (t + u) / teeth;
      outline.emplace_back(r * std::cos(a), r * std::sin(a));
      hole.emplace_back(5.0 * std::cos(a), 5.0 * std::sin(a));
    }
  PartBuilder b;
  b.add(make_prism(outline, -5.0, 5.0, hole), 0);
  return finish(part, b);
}

// M8 eye bolt, zinc plated: threaded shank, collar and ring (High Gloss). A half turn about the
// shank axis (z) maps the twin onto itself exactly: shank, thread and collar are revolved (the
// thread is a revolved groove profile, not a helix) and the ring lies in a plane through the axis.
// So its pose error is ADD-S (discrete symmetry; tests/sim/parts_test.cpp checks it on the mesh).
PartModel eye_bolt() {
  PartModel part = describe("Eye_bolt", Symmetry::discrete, PartCategory::high_gloss, 20, 5);
  part.materials = {material_preset("zinc")};
  PartBuilder b;
  std::vector<Vector2d> shank = {{0, 0}, {3.4, 0}, {4.0, 0.6}};
  add_thread(shank, 0.6, 20.0, 4.0, 3.35, 1.25);
  shank.insert(shank.end(), {{4.0, 20.5}, {4.0, 26.0}, {0, 26.0}});
  b.add(make_revolved(shank, 48), 0, false);
  b.add_convex_piece(make_revolved({{0, 0}, {4, 0}, {4, 26}, {0, 26}}, 16).vertices);
  b.add(make_revolved({{0, 25.5}, {9.0, 25.5}, {9.0, 28.5}, {6.0, 30.5}, {0, 30.5}}, 48), 0);
  // Ring: torus with its axis along y, centre line radius 11 mm, cross-section radius 3.5 mm.
  const Isometry3d ring_pose = translation(0, 0, 30.0 + 11.0) * rotation(Vector3d::UnitX(), kPi / 2);
  const Mesh ring = transformed(make_torus(11.0, 3.5, 48, 16), ring_pose);
  b.add(ring, 0, false);
  // The ring collides as eight convex arcs.
  for (int s = 0; s < 8; ++s) {
    std::vector<Eigen::Vector3f> piece;
    for (int k = 0; k <= 4; ++k) {
      const double a = 2 * kPi * (s + k / 4.0) / 8.0;
      for (const Vector2d& c : circle_points(3.5, 8)) {
        const Vector3d local((11.0 + c.x()) * std::cos(a), (11.0 + c.x()) * std::sin(a), c.y());
        piece.push_back((ring_pose * local).cast<float>());
      }
    }
    b.add_convex_piece(piece);
  }
  b.translate({0.0f, 0.0f, -26.0f});
  return finish(part, b);
}

// Straight push-in tube fitting for 8 mm tube, brass, with a through-bore (High Gloss).
PartModel tube_fitting() {
  PartModel part = describe("Tube_fitting", Symmetry::continuous, PartCategory::high_gloss, 24, 6);
  part.materials = {material_preset("brass")};
  // Closed loop: up the outside, down the 8 mm bore.
  const std::vector<Vector2d> loop = {
      {4.0, -20.0}, {6.5, -20.0}, {7.0, -19.5}, {7.0, -14.0}, {8.5, -13.0}, {8.5, -5.0},
      {6.5, -4.0},  {6.5, 4.0},   {8.5, 5.0},   {8.5, 13.0},  {7.0, 14.0},  {7.0, 19.5},
      {6.5, 20.0},  {4.0, 20.0}};
  PartBuilder b;
  b.add(make_revolved(loop, 64, true), 0, false);
  b.add_convex_piece(make_revolved({{0, -20}, {8.5, -20}, {8.5, 20}, {0, 20}}, 16).vertices);
  return finish(part, b);
}

// 5-pin DIN cable plug: nickel shell, black plastic insert, pins and grip (Complex Shape).
PartModel din_connector() {
  PartModel part = describe("DIN_connector", Symmetry::none, PartCategory::complex_shape, 24, 6);
  part.materials = {material_preset("nickel"), material_preset("black_plastic")};
  PartBuilder b;
  b.add(make_revolved({{7.0, 0.0}, {8.0, 0.0}, {8.0, 14.0}, {7.0, 14.0}}, 64, true), 0, false);
  b.add(make_revolved({{0, 0.0}, {7.05, 0.0}, {7.05, 10.0}, {0, 10.0}}, 48), 1, false);
  for (int k = 0; k < 5; ++k) {  // 180-degree DIN: pins on a 180 degree arc plus the centre pin
    const double a = k < 4 ? kPi * k / 3.0 : 0.0;
    const double r = k < 4 ? 3.5 : 0.0;
    b.add(transformed(make_revolved({{0, 9.5}, {0.5, 9.5}, {0.5, 13.5}, {0, 13.5}}, 12),
                      translation(r * std::cos(a), r * std::sin(a), 0.0)),
          0, false);
  }
  std::vector<Vector2d> grip = {{0, -28.0}, {4.5, -28.0}};
  for (int k = 0; k < 6; ++k) {
    const double z = -26.0 + 3.5 * k;
    const double r = 5.5 + 0.7 * k;
    grip.insert(grip.end(), {{r, z}, {r + 0.6, z + 1.5}});
  }
  grip.insert(grip.end(), {{9.5, -4.0}, {9.5, 0.5}, {6.9, 0.5}, {0, 0.5}});
  b.add(make_revolved(grip, 48), 1, false);
  b.add_convex_piece(make_revolved({{0, 0}, {8, 0}, {8, 14}, {0, 14}}, 16).vertices);
  b.add_convex_piece(make_revolved({{0, -28}, {4.5, -28}, {9.5, -4}, {9.5, 0.5}, {0, 0.5}}, 16).vertices);
  b.translate({0.0f, 0.0f, 7.0f});
  return finish(part, b);
}

// D-shaped outline (DE-9 shell): trapezoid with rounded corners, n points per corner.
std::vector<Vector2d> d_outline(double top_half, double bottom_half, double half_height,
                                double corner, int n) {
  const std::vector<Vector2d> corners = {{bottom_half, -half_height}, {top_half, half_height},
                                         {-top_half, half_height}, {-bottom_half, -half_height}};
  std::vector<Vector2d> out;
  for (size_t c = 0; c < 4; ++c) {
    const Vector2d prev = corners[(c + 3) % 4], here = corners[c], next = corners[(c + 1) % 4];
    const Vector2d a = here + (prev - here).normalized() * corner;
    const Vector2d e = here + (next - here).normalized() * corner;
    for (int k = 0; k <= n; ++k) {  // quadratic Bezier round-off
      const double t = static_cast<double>(k) / n;
      out.push_back((1 - t) * (1 - t) * a + 2 * t * (1 - t) * here + t * t * e);
    }
  }
  return out;
}

// DE-9 D-sub connector: zinc D shell and flange, black plastic housing and insert (Complex Shape).
PartModel dsub_connector() {
  PartModel part = describe("DSub_connector", Symmetry::none, PartCategory::complex_shape, 24, 6);
  part.materials = {material_preset("zinc"), material_preset("black_plastic")};
  PartBuilder b;
  const auto outer = d_outline(8.4, 6.9, 4.1, 1.2, 4);
  std::vector<Vector2d> inner;
  for (const Vector2d& p : outer) inner.push_back(p * 0.88);
  b.add(make_prism(outer, 0.0, 6.0, inner), 0, false);
  b.add(make_prism(inner, 0.0, 3.5), 1, false);  // insert, recessed 2.5 mm
  b.add(transformed(make_box({31.0, 12.5, 1.0}), translation(0, 0, -0.5)), 0, false);
  b.add(transformed(make_box({21.0, 10.5, 12.0}), translation(0, 0, -7.0)), 1);
  b.add_convex_piece(make_prism(outer, 0.0, 6.0).vertices);
  b.add_convex_piece(transformed(make_box({31.0, 12.5, 1.0}), translation(0, 0, -0.5)).vertices);
  return finish(part, b);
}

}  // namespace

std::string to_string(PartCategory c) {
  switch (c) {
    case PartCategory::large_size: return "Large Size";
    case PartCategory::complex_shape: return "Complex Shape";
    case PartCategory::high_gloss: return "High Gloss";
  }
  return "unknown";
}

std::string to_string(Symmetry s) {
  switch (s) {
    case Symmetry::none: return "none";
    case Symmetry::discrete: return "discrete";
    case Symmetry::continuous: return "continuous";
  }
  return "unknown";
}

std::vector<std::string> part_names() {
  return {"Zigzag", "Chrome_screw", "Gear", "Eye_bolt", "Tube_fitting", "DIN_connector",
          "DSub_connector"};
}

PartModel make_part(const std::string& name) {
  if (name == "Zigzag") return zigzag();
  if (name == "Chrome_screw") return chrome_screw();
  if (name == "Gear") return gear();
  if (name == "Eye_bolt") return eye_bolt();
  if (name == "Tube_fitting") return tube_fitting();
  if (name == "DIN_connector") return din_connector();
  if (name == "DSub_connector") return dsub_connector();
  std::string known;
  for (const auto& n : part_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown object '" + name + "'", "object",
              "use one of: " + known + " (or --model FILE for a CAD model)");
}

double mesh_diameter(const Mesh& mesh) {
  double best = 0.0;
  const auto& v = mesh.vertices;
  for (size_t i = 0; i < v.size(); ++i)
    for (size_t j = i + 1; j < v.size(); ++j)
      best = std::max(best, static_cast<double>((v[i] - v[j]).squaredNorm()));
  return std::sqrt(best);
}

PartModel part_from_mesh(const std::string& name, Mesh mesh, const Material& material) {
  material.validate();
  require(!mesh.triangles.empty(), "the model has no triangles", name,
          "pass a triangle mesh (STL, OBJ or PLY) in mm");
  mesh.validate(name);
  PartModel part;
  part.name = name;
  part.materials = {material};
  part.triangle_materials.assign(mesh.triangles.size(), 0);
  const MeshTopology topo = mesh_topology(mesh);
  part.closed = topo.closed();
  if (!part.closed)
    spdlog::warn("model '{}' is not a closed manifold ({} open, {} non-manifold edges); it is "
                 "rendered as is, but visibility and physics may be approximate",
                 name, topo.open_edges, topo.non_manifold_edges);
  part.convex_pieces = {mesh.vertices};
  if (mesh.normals.size() != mesh.vertices.size()) mesh.compute_vertex_normals();
  part.mesh = std::move(mesh);
  part.diameter_mm = mesh_diameter(part.mesh);
  part.symmetry = Symmetry::none;
  part.category = material.material_class == MaterialClass::high_gloss ? PartCategory::high_gloss
                                                                        : PartCategory::complex_shape;
  // About a layer of parts covers the 280 x 190 mm bin floor in a full bin.
  const double footprint = 0.45 * part.diameter_mm * part.diameter_mm;
  part.full_bin_count = std::clamp(static_cast<int>(280.0 * 190.0 * 1.4 / footprint), 4, 40);
  part.low_bin_count = std::clamp(part.full_bin_count / 5, 2, 6);
  return part;
}

MaterialClass PartModel::dominant_material_class() const {
  std::map<MaterialClass, double> area;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3f a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    area[materials[triangle_materials[t]].material_class] += 0.5 * (b - a).cross(c - a).norm();
  }
  MaterialClass best = MaterialClass::matte;
  double best_area = -1.0;
  for (const auto& [c, a] : area)
    if (a > best_area) best = c, best_area = a;
  return best;
}

void PartModel::validate() const {
  mesh.validate("part '" + name + "'");
  require(triangle_materials.size() == mesh.triangles.size(),
          "part needs one material index per triangle", "part '" + name + "'",
          "fill triangle_materials");
  for (uint16_t m : triangle_materials)
    require(m < materials.size(), "material index out of range", "part '" + name + "'",
            "index into the part's materials");
  for (const Material& m : materials) m.validate();
  require(!convex_pieces.empty(), "part has no collision pieces", "part '" + name + "'",
          "add at least one convex piece");
}

}  // namespace binfuse::sim
