#include "binfuse/io/robi.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_png.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

StereoRig small_rig() { return StereoRig::ensenso_default().scaled(0.125); }  // 160 x 128

Pose view_pose(int i) {
  Pose p = look_at({40.0 * i, -30.0 + 7.0 * i, 450.0 + i}, {0, 0, 0}, {0, 1, 0});
  return p;
}
Pose right_of(const Pose& left, const StereoRig& rig) {
  return left * Eigen::Translation3d(rig.baseline_mm, 0, 0);
}

struct ViewData {
  DepthImage depth;
  GrayImage pl, pr, sl, sr;
  DepthImage gt;
};

ViewData random_view(const StereoRig& rig, int seed) {
  cv::RNG rng(static_cast<uint64_t>(seed));
  ViewData v;
  v.depth = DepthImage(rig.left.height, rig.left.width);
  v.gt = DepthImage(rig.left.height, rig.left.width);
  for (int r = 0; r < v.depth.rows; ++r)
    for (int c = 0; c < v.depth.cols; ++c) {
      // Multiples of the depth unit: storable without rounding.
      v.depth(r, c) = rng.uniform(0, 5) == 0 ? 0.0f
                                             : static_cast<float>(rng.uniform(12000, 16000) * rig.depth_unit_mm);
      v.gt(r, c) = static_cast<float>(rng.uniform(12000, 16000) * rig.depth_unit_mm);
    }
  for (GrayImage* g : {&v.pl, &v.pr, &v.sl, &v.sr}) {
    *g = GrayImage(rig.left.height, rig.left.width);
    cv::randu(*g, 0, 256);
  }
  return v;
}

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Writes a 3-view scene (GT depth for views 0 and 2, no Stereo images for view 1).
fs::path write_scene(const fs::path& root, std::vector<ViewData>& data) {
  const StereoRig rig = small_rig();
  RobiWriter w(root, "Gear", 4, false);
  w.write_cameras(rig);
  for (int i = 0; i < 3; ++i) {
    data.push_back(random_view(rig, 100 + i));
    const ViewData& v = data.back();
    const std::string name = "view_" + std::to_string(i);
    if (i == 1)
      w.write_view(name, view_pose(i), right_of(view_pose(i), rig), v.depth, v.pl, v.pr, {}, {});
    else
      w.write_view(name, view_pose(i), right_of(view_pose(i), rig), v.depth, v.pl, v.pr, v.sl, v.sr);
    if (i != 1) w.write_gt_depth(name, view_pose(i), v.gt);
  }
  Pose o1 = Pose::Identity();
  o1.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  o1.translation() = Eigen::Vector3d(12.5, -3.25, 8.0);
  w.write_objects({{"Object_1", o1}, {"Object_2", view_pose(5)}});
  w.finish();
  return w.scene_dir();
}

TEST(Robi, WriteReadRoundTripIsLossless) {
  test::TempDir tmp;
  std::vector<ViewData> data;
  const fs::path dir = write_scene(tmp.path(), data);
  EXPECT_EQ(dir, tmp.path() / "Gear" / "Scene_4");
  ASSERT_TRUE(looks_like_robi_scene(dir));

  const RobiScene s = read_robi_scene(dir);
  EXPECT_EQ(s.object_name, "Gear");
  EXPECT_EQ(s.dataset_root, fs::weakly_canonical(tmp.path()));
  EXPECT_NE(s.rig_source.find("cam"), std::string::npos);
  const StereoRig rig = small_rig();
  EXPECT_TRUE(s.rig.left == rig.left);
  EXPECT_TRUE(s.rig.right == rig.right);
  EXPECT_EQ(s.rig.baseline_mm, rig.baseline_mm);
  EXPECT_EQ(s.rig.depth_unit_mm, rig.depth_unit_mm);
  ASSERT_EQ(s.views.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const RobiView& v = s.views[i];
    EXPECT_EQ(v.name, "view_" + std::to_string(i));
    EXPECT_EQ(v.T_world_camera.matrix(), view_pose(static_cast<int>(i)).matrix());  // bit-exact
    ASSERT_TRUE(v.T_world_right.has_value());
    EXPECT_EQ(v.T_world_right->matrix(), right_of(view_pose(static_cast<int>(i)), rig).matrix());
    EXPECT_TRUE(v.has_pattern);
    EXPECT_EQ(v.has_stereo, i != 1);
    EXPECT_EQ(v.has_gt_depth, i != 1);
    EXPECT_TRUE(same_bits(s.load_depth(i), data[i].depth));
    const auto [pl, pr] = s.load_pattern_pair(i);
    EXPECT_TRUE(same_bits(pl, data[i].pl));
    EXPECT_TRUE(same_bits(pr, data[i].pr));
    if (i != 1) {
      const auto [sl, sr] = s.load_stereo_pair(i);
      EXPECT_TRUE(same_bits(sl, data[i].sl));
      EXPECT_TRUE(same_bits(sr, data[i].sr));
      EXPECT_TRUE(same_bits(s.load_gt_depth(i), data[i].gt));
    } else {
      EXPECT_THROW(s.load_stereo_pair(i), Error);
      EXPECT_THROW(s.load_gt_depth(i), Error);
    }
  }
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_NEAR(s.objects.at("Object_1").translation().x(), 12.5, 0.0);
  EXPECT_EQ(s.objects.at("Object_2").matrix(), view_pose(5).matrix());
  EXPECT_EQ(s.object_model_path(), fs::weakly_canonical(tmp.path()) / "Object_models" / "Gear.stl");
  EXPECT_THROW(s.load_depth(3), Error);
}

TEST(Robi, TrailingSlashAndRelativePathsAreFine) {
  test::TempDir tmp;
  std::vector<ViewData> data;
  const fs::path dir = write_scene(tmp.path(), data);
  const RobiScene a = read_robi_scene(dir.string() + "/");
  EXPECT_EQ(a.object_name, "Gear");
  EXPECT_EQ(a.dataset_root, fs::weakly_canonical(tmp.path()));
  const fs::path cwd = fs::current_path();
  fs::current_path(dir / "Ensenso");
  const RobiScene b = read_robi_scene("..");
  fs::current_path(cwd);
  EXPECT_EQ(b.object_name, "Gear");
  EXPECT_EQ(b.scene_dir, a.scene_dir);
}

TEST(Robi, ListFileIsTheWriteOrder) {
  test::TempDir tmp;
  const StereoRig rig = small_rig();
  RobiWriter w(tmp.path(), "Zigzag", 1, false);
  w.write_cameras(rig);
  const DepthImage d(rig.left.height, rig.left.width, 400.0f);
  for (const char* name : {"view_10", "view_2", "view_7"})
    w.write_view(name, view_pose(1), right_of(view_pose(1), rig), d, {}, {}, {}, {});
  EXPECT_THROW(w.write_view("view_2", view_pose(1), view_pose(1), d, {}, {}, {}, {}), Error);
  EXPECT_FALSE(looks_like_robi_scene(w.scene_dir()));  // list.txt comes last
  w.finish();
  const RobiScene s = read_robi_scene(w.scene_dir());
  ASSERT_EQ(s.views.size(), 3u);
  EXPECT_EQ(s.views[0].name, "view_10");
  EXPECT_EQ(s.views[1].name, "view_2");
  EXPECT_EQ(s.views[2].name, "view_7");
  EXPECT_FALSE(s.views[0].has_pattern);
  EXPECT_FALSE(s.views[0].T_world_right.has_value());
  EXPECT_TRUE(s.objects.empty());
}

TEST(Robi, WriterChecksSizesAndRefusesToClobber) {
  test::TempDir tmp;
  const StereoRig rig = small_rig();
  {
    RobiWriter w(tmp.path(), "Gear", 1, false);
    w.write_cameras(rig);
    EXPECT_THROW(w.write_view("view_0", view_pose(0), view_pose(0), DepthImage(10, 10, 400.0f), {},
                              {}, {}, {}),
                 Error);
    EXPECT_THROW(w.write_view("view_0", view_pose(0), view_pose(0), DepthImage(), {}, {}, {}, {}),
                 Error);
    EXPECT_THROW(w.write_view("bad name", view_pose(0), view_pose(0),
                              DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {}, {}),
                 Error);
    EXPECT_THROW(w.finish(), Error);  // no view
    w.write_view("view_0", view_pose(0), view_pose(0),
                 DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {}, {});
    w.finish();
  }
  EXPECT_THROW(RobiWriter(tmp.path(), "Gear", 1, false), Error);
  // overwrite replaces a ROBI scene (stale files do not survive), but only at finish(): until
  // then, and when the writer stops unfinished, the old scene is there whole ...
  std::ofstream(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_stale.png") << "x";
  auto entries = [&] {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp / "Gear")) ++n;
    return n;
  };
  {
    RobiWriter unfinished(tmp.path(), "Gear", 1, true);
    unfinished.write_view("view_9", view_pose(0), view_pose(0), DepthImage(rig.left.height, rig.left.width, 400.0f),
                          {}, {}, {}, {});
    EXPECT_NE(unfinished.scene_dir(), tmp / "Gear/Scene_1");  // a staging folder beside it
    EXPECT_EQ(entries(), 2u);
  }
  EXPECT_EQ(entries(), 1u);  // the staging folder is gone
  EXPECT_TRUE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_stale.png"));
  EXPECT_FALSE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_view_9.png"));
  {
    RobiWriter again(tmp.path(), "Gear", 1, true);
    again.write_view("view_1", view_pose(0), view_pose(0), DepthImage(rig.left.height, rig.left.width, 400.0f), {},
                     {}, {}, {});
    EXPECT_TRUE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_stale.png"));
    again.finish();
    EXPECT_EQ(again.scene_dir(), tmp / "Gear/Scene_1");
  }
  EXPECT_FALSE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_stale.png"));
  EXPECT_TRUE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_view_1.png"));
  EXPECT_EQ(entries(), 1u);  // nothing set aside is left
  // ... but never an unrelated folder.
  fs::create_directories(tmp / "Gear/Scene_2");
  std::ofstream(tmp / "Gear/Scene_2/precious.txt") << "keep";
  EXPECT_THROW(RobiWriter(tmp.path(), "Gear", 2, true), Error);
  EXPECT_TRUE(fs::exists(tmp / "Gear/Scene_2/precious.txt"));
  EXPECT_THROW(RobiWriter(tmp.path(), "a/b", 1, false), Error);
}

TEST(Robi, TheNextWriterCleansUpAfterAKilledOneAndPutsBackASceneItHadSetAside) {
  test::TempDir tmp;
  const StereoRig rig = small_rig();
  {
    RobiWriter w(tmp.path(), "Gear", 1, false);
    w.write_view("view_0", view_pose(0), view_pose(0), DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {},
                 {});
    w.finish();
  }
  // A pid that no longer runs: a child that has exited.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  // Killed between finish()'s two renames: the old scene set aside, no Scene_1, a staging folder.
  fs::rename(tmp / "Gear/Scene_1", tmp / ("Gear/.Scene_1.old-" + std::to_string(dead)));
  fs::create_directories(tmp / ("Gear/.Scene_1.partial-" + std::to_string(dead)) / "Ensenso");
  RobiWriter next(tmp.path(), "Gear", 1, true);
  EXPECT_TRUE(fs::exists(tmp / "Gear/Scene_1/Ensenso/Depth/DEPTH_view_0.png"));  // put back
  EXPECT_FALSE(fs::exists(tmp / ("Gear/.Scene_1.old-" + std::to_string(dead))));
  EXPECT_FALSE(fs::exists(tmp / ("Gear/.Scene_1.partial-" + std::to_string(dead))));
  EXPECT_EQ(read_robi_scene(tmp / "Gear/Scene_1").views.size(), 1u);
}

TEST(Robi, BuiltInRigIsUsedAndScaledWhenThereAreNoCameraFiles) {
  test::TempDir tmp;
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  RobiWriter w(tmp.path(), "Gear", 1, false);  // no write_cameras
  w.write_view("view_0", view_pose(0), view_pose(0),
               DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {}, {});
  w.finish();
  const RobiScene s = read_robi_scene(w.scene_dir());
  EXPECT_NE(s.rig_source.find("built-in"), std::string::npos);
  EXPECT_EQ(s.rig.left.width, 320);
  EXPECT_NEAR(s.rig.left.cx, rig.left.cx, 1e-12);
  EXPECT_NEAR(s.rig.right.cx, rig.right.cx, 1e-12);
  EXPECT_EQ(s.load_depth(0)(5, 5), 400.0f);
}

TEST(Robi, CameraDirOptionIsUsedWhenRootHasNoCamFolder) {
  test::TempDir tmp;
  const StereoRig rig = small_rig();
  {
    RobiWriter w(tmp / "elsewhere", "Gear", 1, false);
    w.write_cameras(rig);
  }
  RobiWriter w(tmp / "data", "Gear", 1, false);
  w.write_view("view_0", view_pose(0), view_pose(0),
               DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {}, {});
  w.finish();
  RobiReadOptions options;
  options.camera_dir = tmp / "elsewhere" / "cam";
  const RobiScene s = read_robi_scene(w.scene_dir(), options);
  EXPECT_NE(s.rig_source.find("elsewhere"), std::string::npos);
  EXPECT_TRUE(s.rig.right == rig.right);
  options.camera_dir = tmp / "nowhere";
  EXPECT_THROW(read_robi_scene(w.scene_dir(), options), Error);
}

TEST(Robi, GtDepthIsMatchedByPoseWhenNumberedOnItsOwn) {
  // As the public toolkit documents for some scenes: GT view_0 is Ensenso view_2, GT view_1 is
  // Ensenso view_0, in a folder called GT_Depth.
  test::TempDir tmp;
  std::vector<ViewData> data;
  const fs::path dir = write_scene(tmp.path(), data);
  const fs::path gt = dir / "GT_Depth_Raw";
  for (const char* ext : {".png", ".json"}) {
    fs::rename(gt / (std::string("DEPTH_view_0") + ext), gt / (std::string("DEPTH_tmp") + ext));
    fs::rename(gt / (std::string("DEPTH_view_2") + ext), gt / (std::string("DEPTH_view_0") + ext));
    fs::rename(gt / (std::string("DEPTH_tmp") + ext), gt / (std::string("DEPTH_view_1") + ext));
  }
  fs::rename(gt, dir / "GT_Depth");
  const RobiScene s = read_robi_scene(dir);
  EXPECT_EQ(s.gt_depth_dir.filename(), "GT_Depth");
  ASSERT_TRUE(s.views[0].has_gt_depth);
  EXPECT_EQ(s.views[0].gt_depth_name, "view_1");
  EXPECT_TRUE(same_bits(s.load_gt_depth(0), data[0].gt));
  EXPECT_FALSE(s.views[1].has_gt_depth);  // GT DEPTH_view_1 has view_0's pose
  ASSERT_TRUE(s.views[2].has_gt_depth);
  EXPECT_EQ(s.views[2].gt_depth_name, "view_0");
  EXPECT_TRUE(same_bits(s.load_gt_depth(2), data[2].gt));
}

TEST(Robi, MissingRightCameraFileUsesTheEnsensoOffset) {
  test::TempDir tmp;
  const StereoRig rig = small_rig();
  RobiWriter w(tmp.path(), "Gear", 1, false);
  w.write_cameras(rig);
  w.write_view("view_0", view_pose(0), view_pose(0),
               DepthImage(rig.left.height, rig.left.width, 400.0f), {}, {}, {}, {});
  w.finish();
  fs::remove(tmp / "cam/Ensenso_RIGHT.yml");
  const RobiScene s = read_robi_scene(w.scene_dir());
  EXPECT_TRUE(s.rig.left == rig.left);
  EXPECT_NEAR(s.rig.right.cx - s.rig.left.cx, (735.996643 - 379.326874) / 8.0, 1e-9);
  EXPECT_EQ(s.rig.right.fx, rig.left.fx);
  // No LEFT but DEPTH there: the missing file is named (F12), not "no camera files".
  fs::remove(tmp / "cam/Ensenso_LEFT.yml");
  try {
    read_robi_scene(w.scene_dir());
    ADD_FAILURE() << "a cam/ folder without Ensenso_LEFT.yml was read";
  } catch (const Error& e) {
    EXPECT_NE(e.where().find("Ensenso_LEFT.yml"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("Ensenso_LEFT.yml is missing, though Ensenso_DEPTH.yml is there"), std::string::npos)
        << e.what();
  }
  fs::remove(tmp / "cam/Ensenso_DEPTH.yml");  // no camera file at all: the built-in rig (scaled to the images)
  EXPECT_NE(read_robi_scene(w.scene_dir()).rig_source.find("built-in"), std::string::npos);
}

TEST(Robi, AFileGivenAsTheSceneFolderIsNamedAsAFile) {
  test::TempDir tmp;
  std::ofstream(tmp / "frames.json") << "{}";
  try {
    read_robi_scene(tmp / "frames.json");
    ADD_FAILURE() << "a manifest was read as a scene";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("is a file (a frame manifest?), not a ROBI scene folder"), std::string::npos) << e.what();
    EXPECT_NE(e.fix().find("binfuse info and binfuse fuse"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_robi_scene(tmp / "missing"), Error);
}

class RobiBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<ViewData> data;
    dir_ = write_scene(tmp_.path(), data);
  }
  void expect_error_naming(const std::string& file) {
    try {
      const RobiScene s = read_robi_scene(dir_);
      for (size_t i = 0; i < s.views.size(); ++i) {
        s.load_depth(i);
        s.load_pattern_pair(i);
      }
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  }
  test::TempDir tmp_;
  fs::path dir_;
};

TEST_F(RobiBadInput, MissingDepthImage) {
  fs::remove(dir_ / "Ensenso/Depth/DEPTH_view_1.png");
  expect_error_naming("DEPTH_view_1.png");
}

TEST_F(RobiBadInput, MissingPoseFile) {
  fs::remove(dir_ / "Ensenso/Depth/DEPTH_view_2.json");
  expect_error_naming("DEPTH_view_2.json");
}

TEST_F(RobiBadInput, NonRigidPose) {
  std::ofstream(dir_ / "Ensenso/Depth/DEPTH_view_0.json")
      << "{\"cam_pose\": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}";
  expect_error_naming("DEPTH_view_0.json");
}

TEST_F(RobiBadInput, PoseKeyMissing) {
  std::ofstream(dir_ / "Ensenso/Depth/DEPTH_view_0.json") << "{\"pose\": []}";
  expect_error_naming("DEPTH_view_0.json");
}

TEST_F(RobiBadInput, DepthOfTheWrongSize) {
  write_depth_png(dir_ / "Ensenso/Depth/DEPTH_view_1.png", DepthImage(64, 80, 400.0f), 0.03125);
  expect_error_naming("DEPTH_view_1.png");
}

TEST_F(RobiBadInput, CorruptPatternImage) {
  std::ofstream(dir_ / "Ensenso/StereoPattern/RIGHT_view_2.bmp") << "BMgarbage";
  expect_error_naming("RIGHT_view_2.bmp");
}

TEST_F(RobiBadInput, CorruptObjectPoses) {
  std::ofstream(dir_ / "GT_world2obj.json") << "{\"Object_1\": [1, 2, 3]}";
  expect_error_naming("GT_world2obj.json");
}

TEST_F(RobiBadInput, EmptyOrDuplicateList) {
  std::ofstream(dir_ / "Ensenso/list.txt") << "\n  \n";
  expect_error_naming("list.txt");
  std::ofstream(dir_ / "Ensenso/list.txt") << "view_0\nview_0\n";
  expect_error_naming("list.txt");
}

TEST_F(RobiBadInput, WindowsLineEndingsAreFine) {
  std::ofstream(dir_ / "Ensenso/list.txt") << "view_2\r\nview_0\r\n";
  const RobiScene s = read_robi_scene(dir_);
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_EQ(s.views[0].name, "view_2");
}

TEST_F(RobiBadInput, EmptyViewIsAllowed) {
  write_depth_png(dir_ / "Ensenso/Depth/DEPTH_view_1.png", DepthImage(128, 160, 0.0f), 0.03125);
  const RobiScene s = read_robi_scene(dir_);
  EXPECT_EQ(cv::countNonZero(s.load_depth(1)), 0);
}

TEST_F(RobiBadInput, NotASceneFolder) {
  EXPECT_FALSE(looks_like_robi_scene(dir_ / "Ensenso"));
  EXPECT_THROW(read_robi_scene(dir_ / "Ensenso"), Error);
  EXPECT_THROW(read_robi_scene(dir_ / "missing"), Error);
}

// The object names of GT_world2obj.json and the per-instance results, both ways.
TEST(RobiObjectNames, NameAndLabelAreInverse) {
  EXPECT_EQ(object_name(1), "Object_1");
  EXPECT_EQ(object_name(1000000), "Object_1000000");
  for (const int k : {1, 7, 42, 1000000}) EXPECT_EQ(object_label(object_name(k)), k);
  EXPECT_EQ(object_label("Object_x"), -1);
  EXPECT_EQ(object_label("Object"), -1);
  EXPECT_EQ(object_label("Object_99999999999"), -1);  // out of int range
}

}  // namespace
}  // namespace binfuse::io
