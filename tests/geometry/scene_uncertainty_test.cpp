// geometry/scene_uncertainty against a ROBI scene written here with hand-chosen depth: view_0 a
// fronto-parallel plane at 450 mm (every quadric fits exactly, so sigma is the floor sigma_min_mm
// everywhere and the median is that floor), view_1 a plane with no valid depth at all (no estimate,
// median 0); the views in the order asked, the callback before the next view, the JSON report, and
// the errors naming the field.
#include "binfuse/geometry/scene_uncertainty.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/geometry/sigma_statistics.h"
#include "test_support.h"

namespace binfuse::geometry {
namespace {

const StereoRig kRig = StereoRig::ensenso_default().scaled(0.125);  // 160 x 128

io::RobiScene write_scene(const std::filesystem::path& root) {
  io::RobiWriter w(root, "Part", 1, false);
  w.write_cameras(kRig);
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 450);
  const Pose right = T * Eigen::Translation3d(kRig.baseline_mm, 0, 0);
  DepthImage empty(kRig.left.height, kRig.left.width, 0.0f);
  empty(0, 0) = 450.0f;  // one lone valid pixel: no neighbours
  w.write_view("view_0", T, right, DepthImage(kRig.left.height, kRig.left.width, 450.0f), {}, {}, {}, {});
  w.write_view("view_1", T, right, empty, {}, {}, {}, {});
  w.finish();
  return io::read_robi_scene(w.scene_dir());
}

TEST(SceneUncertainty, SigmaOfEachAskedViewInOrder) {
  test::TempDir tmp;
  const io::RobiScene scene = write_scene(tmp.path());
  GeometricUncertaintyConfig config;
  config.sigma_min_mm = 0.05;
  std::vector<std::string> seen;
  const SceneUncertainty r = scene_uncertainty(scene, {1, 0}, config, [&](const ViewUncertainty& v, const GeometricUncertaintyResult& m) {
    seen.push_back(v.name);
    EXPECT_EQ(m.sigma_mm.rows, kRig.left.height);
    EXPECT_EQ(m.sigma_mm.cols, kRig.left.width);
    EXPECT_DOUBLE_EQ(v.median_sigma_mm, median_sigma_mm(m.sigma_mm));
  });
  EXPECT_EQ(seen, (std::vector<std::string>{"view_1", "view_0"}));
  ASSERT_EQ(r.views.size(), 2u);
  EXPECT_EQ(r.scene, scene.scene_dir.string());
  EXPECT_EQ(r.camera, scene.rig_source);
  // view_1: one valid pixel, too few neighbours for any estimate.
  EXPECT_EQ(r.views[0].view, 1u);
  EXPECT_EQ(r.views[0].stats.points, 1u);
  EXPECT_EQ(r.views[0].stats.estimated, 0u);
  EXPECT_EQ(r.views[0].stats.too_few_neighbours, 1u);
  EXPECT_DOUBLE_EQ(r.views[0].median_sigma_mm, 0.0);
  // view_0: the plane; every one of the 160 x 128 points estimated and floored.
  const size_t pixels = static_cast<size_t>(kRig.left.width) * static_cast<size_t>(kRig.left.height);
  EXPECT_EQ(r.views[1].stats.points, pixels);
  EXPECT_EQ(r.views[1].stats.estimated, pixels);
  EXPECT_EQ(r.views[1].stats.floored, pixels);
  EXPECT_FLOAT_EQ(static_cast<float>(r.views[1].median_sigma_mm), 0.05f);

  const nlohmann::json j = to_json(r, config);
  EXPECT_EQ(j["scene"], scene.scene_dir.string());
  EXPECT_EQ(j["neighbours"], 24);
  EXPECT_EQ(j["form"], "centered");
  EXPECT_EQ(j["direction"], "normal");
  ASSERT_EQ(j["views"].size(), 2u);
  EXPECT_EQ(j["views"][0]["view"], "view_1");
  EXPECT_EQ(j["views"][1]["stats"]["estimated"], pixels);
}

TEST(SceneUncertainty, ErrorsNameTheField) {
  test::TempDir tmp;
  const io::RobiScene scene = write_scene(tmp.path());
  try {
    scene_uncertainty(scene, {0, 2}, {});
    FAIL() << "view 2 of 2 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "views");
  }
  GeometricUncertaintyConfig bad;
  bad.neighbours = 5;
  try {
    scene_uncertainty(scene, {0}, bad);
    FAIL() << "N = 5 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "GeometricUncertaintyConfig.neighbours");
  }
  EXPECT_TRUE(scene_uncertainty(scene, {}, {}).views.empty());
  // More neighbours than a 160 x 128 view can give a point (F11): refused before any view is
  // computed (the callback never runs), though the 513 x 513 window would hold them.
  bad = {};
  bad.max_window_radius_px = 256;
  bad.neighbours = 30000;
  bool called = false;
  try {
    scene_uncertainty(scene, {0}, bad, [&](const ViewUncertainty&, const GeometricUncertaintyResult&) { called = true; });
    FAIL() << "N = 30000 was accepted for 160 x 128 images";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "GeometricUncertaintyConfig.neighbours");
    EXPECT_NE(e.problem().find("in a 160x128 depth image"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace binfuse::geometry
