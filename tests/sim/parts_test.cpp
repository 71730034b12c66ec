#include "binfuse/sim/parts.h"

#include <gtest/gtest.h>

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
  EXPECT_FALSE(make_part("Eye_bolt").uses_add_s());
  EXPECT_EQ(make_part("Chrome_screw").dominant_material_class(), MaterialClass::high_gloss);
  EXPECT_EQ(make_part("DIN_connector").materials.size(), 2u);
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
