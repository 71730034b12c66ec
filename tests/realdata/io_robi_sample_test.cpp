// The ROBI reader on ../shared/data/robi-sample, a fixture written independently of binfuse with a
// known truth: a dot-textured plane z_world = 0 seen by two views of a 1/8-scale Ensenso rig.
#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/io/cad_import.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/robi.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

fs::path scene_dir() { return test::shared_data() / "robi-sample" / "Zigzag" / "Scene_1"; }

TEST(RealdataRobiSample, LayoutPosesAndCamerasAreRead) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample");
  const RobiScene s = read_robi_scene(scene_dir());
  EXPECT_EQ(s.object_name, "Zigzag");
  EXPECT_NE(s.rig_source.find("cam"), std::string::npos) << s.rig_source;
  // cam/Ensenso_*.yml as written in the fixture (the Ensenso values times 1/8; note that the
  // fixture scales the principal point as c * s, not (c + 0.5) s - 0.5 as Camera::scaled does).
  EXPECT_EQ(s.rig.left.width, 160);
  EXPECT_EQ(s.rig.left.height, 128);
  EXPECT_EQ(s.rig.left.fx, 135.387131);
  EXPECT_EQ(s.rig.left.fy, 135.387131);
  EXPECT_EQ(s.rig.left.cx, 47.415859);
  EXPECT_EQ(s.rig.right.cx, 91.999580);
  EXPECT_EQ(s.rig.left.cy, 63.679649);
  EXPECT_EQ(s.rig.right.cy, 63.679649);
  EXPECT_EQ(s.rig.left.scaling, 0.125);  // 160 of the Ensenso's 1280 pixels
  EXPECT_EQ(s.rig.baseline_mm, 101.1839);
  EXPECT_EQ(s.rig.depth_unit_mm, 0.03125);
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_EQ(s.views[0].name, "view_0");
  EXPECT_EQ(s.views[1].name, "view_1");
  for (const RobiView& v : s.views) {
    EXPECT_TRUE(v.has_pattern);
    EXPECT_TRUE(v.has_stereo);
    EXPECT_TRUE(v.has_gt_depth);
    ASSERT_TRUE(v.T_world_right.has_value());
    // The right camera sits one baseline along the left camera's x axis.
    const Pose expected_right = v.T_world_camera * Eigen::Translation3d(s.rig.baseline_mm, 0, 0);
    EXPECT_LT((v.T_world_right->matrix() - expected_right.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
  // view_0 looks straight down from 450 mm.
  EXPECT_NEAR((s.views[0].T_world_camera.translation() - Eigen::Vector3d(0, 0, 450)).norm(), 0, 1e-12);
  EXPECT_NEAR(s.views[0].T_world_camera.linear().col(2).z(), -1.0, 1e-12);

  ASSERT_EQ(s.objects.size(), 2u);
  const Pose& o1 = s.objects.at("Object_1");
  EXPECT_NEAR((o1.translation() - Eigen::Vector3d(10, -20, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(o1.linear()).angle(), 0.3, 1e-12);
  const Pose& o2 = s.objects.at("Object_2");
  EXPECT_NEAR((o2.translation() - Eigen::Vector3d(-40, 15, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(std::atan2(o2.linear()(1, 0), o2.linear()(0, 0)), -1.1, 1e-12);
}

// Every valid depth pixel back-projects onto the plane z_world = 0.
void expect_on_plane(const RobiScene& s, size_t view, const DepthImage& depth, const char* what) {
  const Pose& T = s.views[view].T_world_camera;
  size_t valid = 0;
  double worst = 0.0;
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const float z = depth(r, c);
      if (!is_valid_depth(z)) continue;
      ++valid;
      const Eigen::Vector3d p = T * s.rig.left.backproject(c, r, z);
      worst = std::max(worst, std::abs(p.z()));
    }
  EXPECT_GT(valid, static_cast<size_t>(depth.total() / 2)) << what << " view " << view;
  std::cout << what << " view " << view << ": " << valid << " valid, worst abs(z_world) " << worst << " mm\n";
  EXPECT_LT(worst, 0.1) << what << " view " << view << ": worst |z_world| = " << worst << " mm";
}

TEST(RealdataRobiSample, EveryDepthPixelLiesOnThePlaneZWorld0) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample");
  const RobiScene s = read_robi_scene(scene_dir());
  for (size_t v = 0; v < s.views.size(); ++v) {
    expect_on_plane(s, v, s.load_depth(v), "raw depth");
    expect_on_plane(s, v, s.load_gt_depth(v), "GT_Depth_Raw");
  }
}

// The pattern pair agrees with the rig formula x_r = x_l - f B / Z + (cx_r - cx_l): left pixels
// and the right pixels the formula gives see the same dots; with the principal offset ignored
// (the classic mistake) they do not.
double mean_abs_difference(const RobiScene& s, size_t view, double offset_sign) {
  const auto [left, right] = s.load_pattern_pair(view);
  const DepthImage depth = s.load_depth(view);
  double sum = 0.0;
  size_t n = 0;
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const float z = depth(r, c);
      if (!is_valid_depth(z)) continue;
      const double xr = c - s.rig.left.fx * s.rig.baseline_mm / z + offset_sign * s.rig.principal_offset();
      const int x0 = static_cast<int>(std::floor(xr));
      if (x0 < 0 || x0 + 1 >= right.cols) continue;
      const double a = xr - x0;
      const double value = (1 - a) * right(r, x0) + a * right(r, x0 + 1);
      sum += std::abs(value - left(r, c));
      ++n;
    }
  return n > 100 ? sum / static_cast<double>(n) : 1e9;
}

TEST(RealdataRobiSample, PatternPairMatchesTheRigFormula) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample");
  const RobiScene s = read_robi_scene(scene_dir());
  for (size_t v = 0; v < s.views.size(); ++v) {
    const double right_formula = mean_abs_difference(s, v, 1.0);
    const double no_offset = mean_abs_difference(s, v, 0.0);
    std::cout << "view " << v << ": mean abs difference " << right_formula << " (rig formula) vs " << no_offset << " (no principal offset)\n";
    EXPECT_LT(right_formula, 0.5 * no_offset) << "view " << v << ": " << right_formula << " vs " << no_offset;
  }
  const auto [l, r] = s.load_stereo_pair(0);
  EXPECT_EQ(l.cols, 160);
  EXPECT_EQ(r.rows, 128);
}

TEST(RealdataRobiSample, ObjectModelIsTheBox) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample");
  const RobiScene s = read_robi_scene(scene_dir());
  ASSERT_TRUE(fs::exists(s.object_model_path())) << s.object_model_path();
  const Mesh m = import_cad(s.object_model_path());
  EXPECT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_TRUE(edge_topology(m).closed());
  Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR((hi - lo).x(), 20.0f, 1e-4f);
  EXPECT_NEAR((hi - lo).y(), 10.0f, 1e-4f);
  EXPECT_NEAR((hi - lo).z(), 4.0f, 1e-4f);
  EXPECT_NEAR(m.surface_area(), 2.0 * (200 + 80 + 40), 1e-3);
}

TEST(RealdataRobiSample, OpensAsADepthSequence) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample");
  const auto seq = open_depth_sequence(scene_dir());
  ASSERT_EQ(seq->size(), 2u);
  EXPECT_EQ(seq->camera().width, 160);
  EXPECT_EQ(seq->load(1).name, "view_1");
}

}  // namespace
}  // namespace binfuse::io
