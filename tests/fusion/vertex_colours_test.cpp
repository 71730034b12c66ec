// fusion/vertex_colours: the attributes each method's meshes carry, and the colour range of each
// attribute (hand-chosen values: a vertex at the range's low end gets the colour map's first colour,
// one at the high end its last, one halfway its middle).
#include "binfuse/fusion/vertex_colours.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::fusion {
namespace {

io::Rgb turbo_at(float t) { return io::turbo_colours({t}, 0.0f, 1.0f)[0]; }  // t in [0, 1]

Mesh mesh_with(const std::string& attribute, std::vector<float> values) {
  Mesh m;
  m.vertices.resize(values.size(), Eigen::Vector3f::Zero());
  m.vertex_attributes[attribute] = std::move(values);
  return m;
}

TEST(VertexColours, AttributesOfEachMethod) {
  using V = std::vector<std::string>;
  EXPECT_EQ(vertex_attribute_names(FusionMethod::Tsdf), V{"weight"});
  EXPECT_EQ(vertex_attribute_names(FusionMethod::TsdfWthr), V{"weight"});
  for (const FusionMethod m : {FusionMethod::Psdf, FusionMethod::PsdfConstPi, FusionMethod::PsdfConstTau})
    EXPECT_EQ(vertex_attribute_names(m), (V{"sigma", "inlier_probability"})) << to_string(m);
}

TEST(VertexColours, DefaultRangesPerAttributeAndAGivenRange) {
  // sigma: [0, sigma_thr = 0.5 mm]; 0.25 mm is halfway, 2 mm beyond the top is clamped. (Values
  // whose place in the range is exact in binary, as the map has 256 steps.)
  auto c = colour_by_attribute(mesh_with("sigma", {0.0f, 0.25f, 0.5f, 2.0f}), "sigma", 0.5, std::nullopt, "w");
  EXPECT_FLOAT_EQ(c.lo, 0.0f);
  EXPECT_FLOAT_EQ(c.hi, 0.5f);
  ASSERT_EQ(c.colours.size(), 4u);
  EXPECT_EQ(c.colours[0], turbo_at(0.0f));
  EXPECT_EQ(c.colours[1], turbo_at(0.5f));
  EXPECT_EQ(c.colours[2], turbo_at(1.0f));
  EXPECT_EQ(c.colours[3], turbo_at(1.0f));
  // weight: [0, the largest weight = 8]; 2 is a quarter.
  c = colour_by_attribute(mesh_with("weight", {2.0f, 8.0f, 4.0f}), "weight", 0.8, std::nullopt, "w");
  EXPECT_FLOAT_EQ(c.hi, 8.0f);
  EXPECT_EQ(c.colours[0], turbo_at(0.25f));
  EXPECT_EQ(c.colours[1], turbo_at(1.0f));
  EXPECT_EQ(c.colours[2], turbo_at(0.5f));
  // inlier_probability: [0, 1] as it is.
  c = colour_by_attribute(mesh_with("inlier_probability", {0.75f}), "inlier_probability", 0.8, std::nullopt, "w");
  EXPECT_FLOAT_EQ(c.hi, 1.0f);
  EXPECT_EQ(c.colours[0], turbo_at(0.75f));
  // A given range replaces the default: sigma over [0.25, 0.75]; 0.1 is clamped to the low end.
  c = colour_by_attribute(mesh_with("sigma", {0.1f, 0.375f, 0.75f}), "sigma", 0.5, std::pair(0.25f, 0.75f), "w");
  EXPECT_FLOAT_EQ(c.lo, 0.25f);
  EXPECT_FLOAT_EQ(c.hi, 0.75f);
  EXPECT_EQ(c.colours[0], turbo_at(0.0f));
  EXPECT_EQ(c.colours[1], turbo_at(0.25f));
  EXPECT_EQ(c.colours[2], turbo_at(1.0f));
  // An empty mesh (nothing passed the gate) has no largest weight: the range stays [0, 1].
  c = colour_by_attribute(mesh_with("weight", {}), "weight", 0.8, std::nullopt, "w");
  EXPECT_TRUE(c.colours.empty());
  EXPECT_FLOAT_EQ(c.hi, 1.0f);
}

TEST(VertexColours, MissingAttributeNamesTheAvailableOnes) {
  Mesh m = mesh_with("sigma", {0.1f});
  m.vertex_attributes["inlier_probability"] = {0.9f};
  try {
    colour_by_attribute(m, "weight", 0.8, std::nullopt, "--colour-by weight");
    ADD_FAILURE() << "a missing attribute was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "--colour-by weight");
    EXPECT_EQ(e.problem(), "the mesh has no vertex attribute 'weight'");
    EXPECT_EQ(e.fix(), "use one of: inlier_probability, sigma");
  }
}

}  // namespace
}  // namespace binfuse::fusion
