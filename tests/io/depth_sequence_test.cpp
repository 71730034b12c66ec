#include "binfuse/io/depth_sequence.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

TEST(DepthSequence, OpensARobiScene) {
  test::TempDir tmp;
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.125);
  RobiWriter w(tmp.path(), "Gear", 2, false);
  w.write_cameras(rig);
  const Pose p0 = look_at({0, 0, 450}, {0, 0, 0});
  const Pose p1 = look_at({100, 0, 450}, {0, 0, 0});
  w.write_view("view_0", p0, p0, DepthImage(rig.left.height, rig.left.width, 450.0f), {}, {}, {}, {});
  w.write_view("view_1", p1, p1, DepthImage(rig.left.height, rig.left.width, 460.0f), {}, {}, {}, {});
  w.finish();
  const auto seq = open_depth_sequence(w.scene_dir());
  ASSERT_EQ(seq->size(), 2u);
  EXPECT_TRUE(seq->camera() == rig.left);
  const DepthFrame f = seq->load(1);
  EXPECT_EQ(f.name, "view_1");
  EXPECT_EQ(f.depth_mm(3, 4), 460.0f);
  EXPECT_EQ(f.T_world_camera.matrix(), p1.matrix());
  EXPECT_NE(seq->description().find("Gear"), std::string::npos);
  EXPECT_THROW(seq->load(2), Error);
}

TEST(DepthSequence, OpensAManifest) {
  test::TempDir tmp;
  cv::imwrite((tmp / "d.png").string(), cv::Mat_<uint16_t>(2, 3, uint16_t{812}));
  std::ofstream(tmp / "m.json") << R"({
    "camera": {"width": 3, "height": 2, "fx": 10, "fy": 10, "cx": 1, "cy": 0.5},
    "depth_scale_mm_per_unit": 0.5, "pose_convention": "T_world_camera", "pose_unit": "mm",
    "frames": [{"depth": "d.png", "pose": [1,0,0,1, 0,1,0,2, 0,0,1,3, 0,0,0,1]}]})";
  const auto seq = open_depth_sequence(tmp / "m.json");
  ASSERT_EQ(seq->size(), 1u);
  EXPECT_EQ(seq->camera().fx, 10.0);
  const DepthFrame f = seq->load(0);
  EXPECT_EQ(f.name, "d");
  EXPECT_EQ(f.depth_mm(1, 2), 406.0f);
  EXPECT_EQ(f.T_world_camera.translation(), Eigen::Vector3d(1, 2, 3));
  // A data root on the command line overrides the manifest's folder.
  fs::create_directories(tmp / "other");
  EXPECT_THROW(open_depth_sequence(tmp / "m.json", {}, tmp / "other"), Error);
}

TEST(DepthSequence, RejectsOtherInputs) {
  test::TempDir tmp;
  EXPECT_THROW(open_depth_sequence(tmp / "missing"), Error);
  EXPECT_THROW(open_depth_sequence(tmp.path()), Error);  // folder, not a scene
  std::ofstream(tmp / "x.ply") << "ply\n";
  EXPECT_THROW(open_depth_sequence(tmp / "x.ply"), Error);
}

}  // namespace
}  // namespace binfuse::io
