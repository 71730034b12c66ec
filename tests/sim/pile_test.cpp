#include "binfuse/sim/pile.h"

#include <gtest/gtest.h>

#include <array>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"
#include "binfuse/sim/parts.h"

namespace binfuse::sim {
namespace {

const Eigen::Vector3d kBox(30, 20, 12);

SimScene box_scene() {
  SimScene s;
  s.parts.push_back(part_from_mesh("box", make_box(kBox), material_preset("matte")));
  return s;
}

std::array<Eigen::Vector3d, 8> corners(const Pose& pose, const Eigen::Vector3d& half) {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<size_t>(i)] = pose * Eigen::Vector3d((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                                                       (i & 4 ? 1 : -1) * half.z());
  return c;
}

// Separating-axis test for two oriented boxes (independent of Bullet): true when they overlap.
bool boxes_overlap(const Pose& a, const Pose& b, const Eigen::Vector3d& half) {
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) axes.push_back(a.linear().col(i)), axes.push_back(b.linear().col(i));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = a.linear().col(i).cross(b.linear().col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  const auto ca = corners(a, half), cb = corners(b, half);
  for (const auto& axis : axes) {
    double a0 = 1e30, a1 = -1e30, b0 = 1e30, b1 = -1e30;
    for (const auto& p : ca) a0 = std::min(a0, p.dot(axis)), a1 = std::max(a1, p.dot(axis));
    for (const auto& p : cb) b0 = std::min(b0, p.dot(axis)), b1 = std::max(b1, p.dot(axis));
    if (a1 < b0 || b1 < a0) return false;
  }
  return true;
}

TEST(Pile, FullBinOfBoxesIsInsideAtRestAndNotInterpenetrating) {
  const SimScene scene = box_scene();
  PileConfig config;
  config.num_parts = 36;
  config.seed = 5;
  const PileResult r = drop_pile(scene, 0, config);
  EXPECT_TRUE(r.at_rest);
  ASSERT_EQ(r.objects.size(), 36u);
  const BinConfig& bin = scene.bin;
  const double tol = 0.6;  // mm: Bullet's collision margin (0.2 mm) plus solver slop
  for (const SceneObject& o : r.objects)
    for (const auto& p : corners(o.T_world_object, kBox / 2)) {
      EXPECT_LT(std::abs(p.x()), bin.inner_length_mm / 2 + tol);
      EXPECT_LT(std::abs(p.y()), bin.inner_width_mm / 2 + tol);
      EXPECT_GT(p.z(), -tol);
    }
  // Boxes shrunk by the tolerance must not overlap.
  const Eigen::Vector3d shrunk = kBox / 2 - Eigen::Vector3d::Constant(tol);
  int overlaps = 0;
  for (size_t i = 0; i < r.objects.size(); ++i)
    for (size_t j = i + 1; j < r.objects.size(); ++j)
      overlaps += boxes_overlap(r.objects[i].T_world_object, r.objects[j].T_world_object, shrunk) ? 1 : 0;
  EXPECT_EQ(overlaps, 0);
  // Stacked: some box rests on another (a single box's centre is at most 15 mm high, on edge).
  double highest = 0;
  for (const SceneObject& o : r.objects) highest = std::max(highest, o.T_world_object.translation().z());
  EXPECT_GT(highest, 16.0);
}

TEST(Pile, SameSeedSameResultOtherSeedOtherPile) {
  const SimScene scene = box_scene();
  PileConfig config;
  config.num_parts = 8;
  config.seed = 1;
  const PileResult a = drop_pile(scene, 0, config), b = drop_pile(scene, 0, config);
  config.seed = 2;
  const PileResult c = drop_pile(scene, 0, config);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i)
    EXPECT_EQ(a.objects[i].T_world_object.matrix(), b.objects[i].T_world_object.matrix());
  EXPECT_FALSE(a.objects[0].T_world_object.isApprox(c.objects[0].T_world_object, 1e-3));
}

TEST(Pile, LowBinOfGearsIsSeparatedAndAtRest) {
  SimScene scene;
  scene.parts.push_back(make_part("Gear"));
  PileConfig config;
  config.bin = "low";
  config.seed = 3;
  const PileResult r = drop_pile(scene, 0, config);
  EXPECT_TRUE(r.at_rest);
  ASSERT_EQ(static_cast<int>(r.objects.size()), scene.parts[0].low_bin_count);
  for (const SceneObject& o : r.objects) {
    // A gear lying on the floor: its centre is at most its half-diameter above the floor.
    EXPECT_LT(o.T_world_object.translation().z(), 0.5 * scene.parts[0].diameter_mm + 1.0);
    EXPECT_GT(o.T_world_object.translation().z(), 4.0);
  }
  for (size_t i = 0; i < r.objects.size(); ++i)
    for (size_t j = i + 1; j < r.objects.size(); ++j)
      EXPECT_GT((r.objects[i].T_world_object.translation() - r.objects[j].T_world_object.translation()).norm(),
                scene.parts[0].diameter_mm * 0.9);
}

// Issue 3: full bins of lying cylinders (screws), flat gears and long sheets (Zigzag) used to creep
// at about 1 mm/s (contact jitter turning the friction directions) and some missed the rest test
// within 15 s. With static friction anchors they settle in a few seconds, well before the strong
// damping at 60 % of the limit, and stay put over a 4x longer hold window.
TEST(Pile, FullBinsOfScrewsGearsAndZigzagsComeToRest) {
  for (const std::string name : {"Chrome_screw", "Gear", "Zigzag"}) {
    SimScene scene;
    scene.parts.push_back(make_part(name));
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      PileConfig config;
      config.seed = seed;
      const PileResult r = drop_pile(scene, 0, config);
      EXPECT_TRUE(r.at_rest) << name << " seed " << seed << ": last window " << r.last_motion_mm << " mm, "
                             << r.last_turn_deg << " deg";
      EXPECT_LT(r.simulated_s, 0.6 * config.max_time_s) << name << " seed " << seed;
      EXPECT_LT(r.last_motion_mm, config.rest_motion_mm);
      EXPECT_EQ(static_cast<int>(r.objects.size()), scene.parts[0].full_bin_count) << name;
    }
    PileConfig strict;
    strict.seed = 1;
    strict.rest_hold_s = 2.0;
    const PileResult r = drop_pile(scene, 0, strict);
    EXPECT_TRUE(r.at_rest) << name << " under a 2 s hold: " << r.last_motion_mm << " mm, " << r.last_turn_deg
                           << " deg";
  }
}

TEST(Pile, BadConfigIsAClearError) {
  const SimScene scene = box_scene();
  PileConfig config;
  config.bin = "medium";
  EXPECT_THROW(drop_pile(scene, 0, config), Error);
  EXPECT_THROW(drop_pile(scene, 3, PileConfig{}), Error);
}

// F11 (docs/reliability.md): at most kMaxBinLoadFactor full bins' worth of parts, refused naming
// num_parts before the physics runs (100000 parts used to run on and on).
TEST(Pile, MorePartsThanABinHoldsIsRefusedNamingNumParts) {
  SimScene scene;
  scene.parts.push_back(make_part("Gear"));
  EXPECT_EQ(scene.parts[0].full_bin_count, 18);
  EXPECT_EQ(max_num_parts(scene.parts[0]), 72);
  EXPECT_NO_THROW(check_num_parts(72, scene.parts[0]));
  EXPECT_NO_THROW(check_num_parts(0, scene.parts[0]));
  for (const int parts : {73, 100000}) {
    PileConfig config;
    config.bin = "low";
    config.num_parts = parts;
    try {
      drop_pile(scene, 0, config);
      ADD_FAILURE() << parts << " parts were dropped";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "num_parts");
      EXPECT_EQ(e.problem(), std::to_string(parts) +
                                 " parts of Gear do not fit a bin: at most 72 (4 times the 18 of a full bin)");
      EXPECT_EQ(e.fix(), "use 0 for the default (18 in a full bin, 5 in a low bin) or at most 72");
    }
  }
}

}  // namespace
}  // namespace binfuse::sim
