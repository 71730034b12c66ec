#include "binfuse/sim/simulated_view.h"

#include <gtest/gtest.h>

#include "binfuse/core/parallel.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {
namespace {

// A chrome box (mirror bounce), a brass box and a matte box on the bin floor.
SimScene three_boxes(const std::vector<std::string>& materials) {
  SimScene s;
  const std::vector<Eigen::Vector3d> centres = {{-60, 0, 12}, {10, 25, 10}, {60, -20, 8}};
  const std::vector<Eigen::Vector3d> sizes = {{50, 40, 24}, {40, 30, 20}, {30, 50, 16}};
  for (size_t k = 0; k < 3; ++k) {
    s.parts.push_back(part_from_mesh("box" + std::to_string(k), make_box(sizes[k]), material_preset(materials[k])));
    SceneObject o;
    o.part = static_cast<int>(k);
    o.T_world_object = Pose::Identity();
    o.T_world_object.translation() = centres[k];
    s.objects.push_back(o);
  }
  return s;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Noise that cannot move a grey value (sigma about 1e-13): images of different noise streams then
// agree wherever their radiance does.
RenderConfig noiseless() {
  RenderConfig c;
  c.sensor.read_noise_dn = 0.0;
  c.sensor.full_well_electrons = 1e30;
  return c;
}

const Pose kInclined = look_at({-40, -160, 380}, {0, 0, 10}, Eigen::Vector3d::UnitZ());

TEST(SimulatedView, SharedHitsGiveTheImagesOfEachPairTracedOnItsOwn) {
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const SimScene scene = three_boxes({"chrome", "brass", "matte"});
  const RayScene rays(scene);
  const RenderConfig all = noiseless();
  const ViewImages shared = render_view(rays, rig, kInclined, all, 9);

  // The pattern pair traced on its own (no projector-off or sprayed pair requested).
  RenderConfig pattern_only = all;
  pattern_only.projector_off_images = pattern_only.sprayed_images = false;
  const ViewImages alone = render_view(rays, rig, kInclined, pattern_only, 9);
  EXPECT_TRUE(same(shared.pattern_left, alone.pattern_left));
  EXPECT_TRUE(same(shared.pattern_right, alone.pattern_right));
  EXPECT_TRUE(alone.stereo_left.empty() && alone.sprayed_left.empty());

  // The sprayed pair is the pattern pair of the same scene with every part sprayed matte, traced
  // separately (its own ray casts, shading and noise stream).
  const SimScene sprayed_scene = three_boxes({"sprayed", "sprayed", "sprayed"});
  const ViewImages sprayed = render_view(RayScene(sprayed_scene), rig, kInclined, pattern_only, 9);
  EXPECT_TRUE(same(shared.sprayed_left, sprayed.pattern_left));
  EXPECT_TRUE(same(shared.sprayed_right, sprayed.pattern_right));
  // ... and differs from the real pattern pair on the mirror-like parts.
  EXPECT_FALSE(same(shared.sprayed_left, shared.pattern_left));

  // The projector-off pair does not depend on which other pairs are rendered.
  RenderConfig off_too = pattern_only;
  off_too.projector_off_images = true;
  const ViewImages with_off = render_view(rays, rig, kInclined, off_too, 9);
  EXPECT_TRUE(same(shared.stereo_left, with_off.stereo_left));
  EXPECT_TRUE(same(shared.stereo_right, with_off.stereo_right));
  EXPECT_TRUE(same(shared.exact_depth, alone.exact_depth));
  EXPECT_TRUE(same(shared.labels, alone.labels));
}

TEST(SimulatedView, EqualsItsStagesRunOneAfterTheOtherForAnyThreadCount) {
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const SimScene scene = three_boxes({"zinc", "black_plastic", "polished_steel"});
  const RayScene rays(scene);
  const RenderConfig render;
  const MatcherConfig matcher;
  // Independent truth: the stages called one by one on a single thread.
  ViewImages images;
  DepthImage raw, sprayed;
  Visibility vis;
  cv::Mat_<uint8_t> right_visible;
  {
    const ThreadLimit one(1);
    images = render_view(rays, rig, kInclined, render, 4);
    const ShiftRange range = shift_range_for_bin(rig, kInclined, scene.bin);
    raw = match_depth(images.pattern_left, images.pattern_right, rig, range, matcher);
    sprayed = match_depth(images.sprayed_left, images.sprayed_right, rig, range, matcher);
    vis = compute_visibility(rays, rig.left, kInclined, images.labels);
    right_visible = right_visible_mask(rig, images.exact_depth, images.exact_depth_right);
  }
  ASSERT_GT(cv::countNonZero(raw > 0), 1000);
  for (int threads : {1, 2, 3}) {
    const ThreadLimit limit(threads);
    const SimulatedView v = simulate_view(rays, rig, kInclined, scene.bin, render, matcher, 4);
    EXPECT_TRUE(same(v.images.pattern_left, images.pattern_left)) << threads;
    EXPECT_TRUE(same(v.images.stereo_right, images.stereo_right)) << threads;
    EXPECT_TRUE(same(v.images.sprayed_right, images.sprayed_right)) << threads;
    EXPECT_TRUE(same(v.raw_depth, raw)) << threads;
    EXPECT_TRUE(same(v.sprayed_depth, sprayed)) << threads;
    EXPECT_TRUE(same(v.right_visible, right_visible)) << threads;
    EXPECT_EQ(v.visibility.projected_px, vis.projected_px) << threads;
    EXPECT_EQ(v.visibility.visible_px, vis.visible_px) << threads;
  }
}

}  // namespace
}  // namespace binfuse::sim
