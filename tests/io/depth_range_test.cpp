// io/depth_range: the depth range and valid share of hand-made depth maps, and the image counts of
// a written ROBI scene (all values counted by hand).
#include "binfuse/io/depth_range.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(DepthRange, ValidDepthOnlyAcrossMaps) {
  DepthRange r;
  EXPECT_EQ(r.valid_percent(), 0.0);  // no pixel yet
  DepthImage a(2, 2, 0.0f);
  a(0, 0) = 400.0f;
  a(0, 1) = 512.5f;
  a(1, 0) = std::nanf("");  // invalid: NaN, 0 and negative depths do not count
  a(1, 1) = -3.0f;
  r.add(a);
  EXPECT_EQ(r.valid, 2u);
  EXPECT_EQ(r.total, 4u);
  EXPECT_DOUBLE_EQ(r.min_mm, 400.0);
  EXPECT_DOUBLE_EQ(r.max_mm, 512.5);
  r.add(DepthImage(2, 3, 0.0f));        // an empty view: 6 more pixels, none valid
  DepthImage b(1, 2, 380.25f);          // a nearer one
  b(0, 1) = std::numeric_limits<float>::infinity();
  r.add(b);
  EXPECT_EQ(r.valid, 3u);
  EXPECT_EQ(r.total, 12u);
  EXPECT_DOUBLE_EQ(r.min_mm, 380.25);
  EXPECT_DOUBLE_EQ(r.max_mm, 512.5);
  EXPECT_DOUBLE_EQ(r.valid_percent(), 25.0);  // 3 of 12
}

TEST(DepthRange, RobiSceneSummaryCountsImagesAndBothDepths) {
  test::TempDir tmp;
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.125);  // 160 x 128
  const int w = rig.left.width, h = rig.left.height;
  RobiWriter writer(tmp.path(), "Gear", 1, false);
  writer.write_cameras(rig);
  // Two viewpoints: GT depth is matched to a view by its pose, too.
  const Pose left0 = look_at({0, 0, 450}, {0, 0, 0}, {0, 1, 0}), left1 = look_at({60, -20, 440}, {0, 0, 0}, {0, 1, 0});
  const auto right_of = [&](const Pose& left) { return left * Eigen::Translation3d(rig.baseline_mm, 0, 0); };
  // Depths are multiples of the depth unit (0.03125 mm), so the PNGs store them exactly.
  DepthImage raw0(h, w, 0.0f), raw1(h, w, 500.0f), sprayed(h, w, 0.0f);
  raw0(0, 0) = 410.0f;
  raw0(5, 7) = 430.5f;                                 // view_0: 2 valid pixels
  sprayed.rowRange(0, h / 2).setTo(420.25f);           // half of view_1's sprayed depth
  const GrayImage grey(h, w, uint8_t(128));
  writer.write_view("view_0", left0, right_of(left0), raw0, grey, grey, grey, grey);  // pattern and projector-off pairs
  writer.write_view("view_1", left1, right_of(left1), raw1, grey, grey, {}, {});      // pattern pair only
  writer.write_gt_depth("view_1", left1, sprayed);
  writer.finish();

  const RobiSceneSummary s = summarize_robi_scene(read_robi_scene(writer.scene_dir()));
  EXPECT_EQ(s.pattern_pairs, 2u);
  EXPECT_EQ(s.stereo_pairs, 1u);
  EXPECT_EQ(s.gt_depth_views, 1u);
  const size_t pixels = size_t(w) * size_t(h);
  EXPECT_EQ(s.raw.total, 2 * pixels);
  EXPECT_EQ(s.raw.valid, 2 + pixels);
  EXPECT_DOUBLE_EQ(s.raw.min_mm, 410.0);
  EXPECT_DOUBLE_EQ(s.raw.max_mm, 500.0);
  EXPECT_EQ(s.sprayed.total, pixels);  // only view_1 has GT_Depth_Raw
  EXPECT_EQ(s.sprayed.valid, pixels / 2);
  EXPECT_DOUBLE_EQ(s.sprayed.min_mm, 420.25);
  EXPECT_DOUBLE_EQ(s.sprayed.max_mm, 420.25);
  EXPECT_DOUBLE_EQ(s.sprayed.valid_percent(), 50.0);
}

}  // namespace
}  // namespace binfuse::io
