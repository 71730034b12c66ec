#include "binfuse/sim/parts.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {
namespace {

TEST(Parts, AllSevenAreClosedWithPlausibleSizes) {
  // Expected diameters (mm) from the designed dimensions, with a tolerance for tessellation.
  const std::map<std::string, std::pair<double, double>> size_range = {
      {"Zigzag", {120, 150}},       {"Chrome_screw", {48, 52}},  {"Gear", {43, 45.5}},
      {"Eye_bolt", {55, 60}},       {"Tube_fitting", {40, 45}},  {"DIN_connector", {40, 46}},
      {"DSub_connector", {31, 38}}};
  ASSERT_EQ(part_names().size(), 7u);
  for (const std::string& name : part_names()) {
    SCOPED_TRACE(name);
    const PartModel part = make_part(name);
    EXPECT_NO_THROW(part.validate());
    EXPECT_TRUE(part.closed);
    EXPECT_GT(signed_volume(part.mesh), 0.0);  // outward orientation
    const auto [lo, hi] = size_range.at(name);
    EXPECT_GE(part.diameter_mm, lo);
    EXPECT_LE(part.diameter_mm, hi);
    EXPECT_FALSE(part.convex_pieces.empty());
    EXPECT_GT(part.full_bin_count, part.low_bin_count);
  }
}

TEST(Parts, EveryComponentIsClosedAndCategoriesMatchTheSpec) {
  // Each component is a closed manifold; the union may overlap, so check edges per component by
  // checking the whole mesh has no open edges (components do not share vertices).
  for (const std::string& name : part_names())
    EXPECT_TRUE(mesh_topology(make_part(name).mesh).closed()) << name;
  EXPECT_EQ(make_part("Zigzag").category, PartCategory::large_size);
  EXPECT_EQ(make_part("DIN_connector").category, PartCategory::complex_shape);
  EXPECT_EQ(make_part("DSub_connector").category, PartCategory::complex_shape);
  for (const char* n : {"Chrome_screw", "Gear", "Eye_bolt", "Tube_fitting"})
    EXPECT_EQ(make_part(n).category, PartCategory::high_gloss) << n;
  EXPECT_TRUE(make_part("Chrome_screw").uses_add_s());
  EXPECT_TRUE(make_part("Eye_bolt").uses_add_s());
  EXPECT_FALSE(make_part("DSub_connector").uses_add_s());
  EXPECT_EQ(make_part("Chrome_screw").dominant_material_class(), MaterialClass::high_gloss);
  EXPECT_EQ(make_part("DIN_connector").materials.size(), 2u);
}

// The farthest any vertex lands from the nearest vertex of the mesh under `r` (brute force), mm.
double farthest_moved_vertex(const Mesh& mesh, const Eigen::Matrix3d& r) {
  double worst = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Eigen::Vector3d p = r * v.cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3f& w : mesh.vertices) best = std::min(best, (p - w.cast<double>()).squaredNorm());
    worst = std::max(worst, std::sqrt(best));
  }
  return worst;
}

// The symmetry metadata against the meshes themselves (SPEC §10.2: ADD-S for parts with rotational
// symmetry): a part marked symmetric maps its vertices onto its vertices under a 1/n turn about a
// coordinate axis; a part marked "none" moves some vertex at least a voxel (0.5 mm) away from every
// vertex under every such turn.
TEST(Parts, SymmetryMetadataMatchesTheMeshes) {
  for (const std::string& name : part_names()) {
    SCOPED_TRACE(name);
    const PartModel part = make_part(name);
    double closest = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis)
      for (int n : {2, 3, 4, 6})
        closest = std::min(closest, farthest_moved_vertex(
                                        part.mesh, Eigen::AngleAxisd(2.0 * std::numbers::pi / n, Eigen::Vector3d::Unit(axis))
                                                       .toRotationMatrix()));
    if (part.uses_add_s())
      EXPECT_LT(closest, 1e-3);
    else
      EXPECT_GT(closest, 0.5);
  }
}

TEST(Parts, UnknownNameAndBadMaterialAreClearErrors) {
  EXPECT_THROW(make_part("Sprocket"), Error);
  try {
    make_part("Sprocket");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Sprocket"), std::string::npos);
    EXPECT_NE(e.fix().find("Zigzag"), std::string::npos);
  }
  EXPECT_THROW(material_preset("unobtainium"), Error);
}

TEST(Parts, FromMeshWarnsOnOpenMeshButKeepsIt) {
  Mesh box = make_box({30, 20, 10});
  PartModel closed = part_from_mesh("box", box, material_preset("matte"));
  EXPECT_TRUE(closed.closed);
  EXPECT_NEAR(closed.diameter_mm, std::sqrt(900.0 + 400.0 + 100.0), 1e-4);
  box.triangles.pop_back();
  PartModel open = part_from_mesh("open box", box, material_preset("chrome"));
  EXPECT_FALSE(open.closed);
  EXPECT_EQ(open.mesh.num_triangles(), box.triangles.size());
  EXPECT_EQ(open.category, PartCategory::high_gloss);
  EXPECT_THROW(part_from_mesh("empty", Mesh{}, material_preset("matte")), Error);
}

}  // namespace
}  // namespace binfuse::sim
