// eval/detection_scene against hand-made scenes: a ROBI folder whose views each have one or two
// valid depth pixels (their world points computed by hand from the pinhole and the view pose), the
// view chosen by default (the one looking down), by name and by index, the GT depth instead of the
// raw one, a PLY cloud taken as it is, and which ground truth each scene is labelled against.
#include "binfuse/eval/detection_scene.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/io/ply.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

namespace fs = std::filesystem;

const StereoRig kRig = StereoRig::ensenso_default().scaled(0.125);  // 160 x 128

// view_0 looks along world +x (not down); view_1 looks straight down (world -z) from z = 600.
Pose view_pose(int i) {
  Pose T = Pose::Identity();
  if (i == 0) {
    T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: x_cam = -y_world, y_cam = -z_world, z_cam = +x_world
    T.translation() = Eigen::Vector3d(-300, 10, 50);
  } else {
    T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(20, -30, 600);
  }
  return T;
}

DepthImage depth_with(std::initializer_list<std::tuple<int, int, float>> pixels) {
  DepthImage d(kRig.left.height, kRig.left.width, 0.0f);
  for (const auto& [x, y, z] : pixels) d(y, x) = z;
  return d;
}

// The world point behind pixel (x, y) at depth z of view i, by the pinhole formula.
Eigen::Vector3d world_point(int i, int x, int y, double z) {
  const Camera& c = kRig.left;
  return view_pose(i) * Eigen::Vector3d((x - c.cx) / c.fx * z, (y - c.cy) / c.fy * z, z);
}

fs::path write_scene(const fs::path& root, int number, bool with_truth) {
  io::RobiWriter w(root, "Part", number, false);
  w.write_cameras(kRig);
  const auto right = [](const Pose& T) { return T * Eigen::Translation3d(kRig.baseline_mm, 0, 0); };
  w.write_view("view_0", view_pose(0), right(view_pose(0)), depth_with({{10, 20, 400.0f}, {100, 50, 500.0f}}), {}, {},
               {}, {});
  w.write_view("view_1", view_pose(1), right(view_pose(1)), depth_with({{5, 5, 300.0f}}), {}, {}, {}, {});
  w.write_gt_depth("view_1", view_pose(1), depth_with({{7, 9, 350.0f}}));
  if (with_truth) w.write_objects({{"Object_1", Pose(Eigen::Translation3d(1, 2, 3))}});
  w.finish();
  return w.scene_dir();
}

void expect_point(const Eigen::Vector3f& p, const Eigen::Vector3d& expected) {
  EXPECT_LT((p.cast<double>() - expected).norm(), 1e-3) << p.transpose() << " vs " << expected.transpose();
}

TEST(DetectionScene, RobiViewBackProjectedIntoTheWorld) {
  test::TempDir tmp;
  const fs::path dir = write_scene(tmp.path(), 1, true);
  const DetectionScene top = load_detection_scene(dir);  // view_1 looks down
  ASSERT_EQ(top.cloud.size(), 1u);
  expect_point(top.cloud.points[0], world_point(1, 5, 5, 300.0));
  EXPECT_TRUE(top.cloud.normals.empty());
  EXPECT_EQ(top.input, "view_1 raw depth");
  EXPECT_EQ(top.view, std::optional<size_t>(1));
  EXPECT_TRUE(top.T_world_camera.isApprox(view_pose(1), 1e-9));
  ASSERT_TRUE(top.viewpoint && top.robi);
  EXPECT_TRUE(top.viewpoint->isApprox(Eigen::Vector3d(20, -30, 600), 1e-9));
  EXPECT_EQ(top.robi->views.size(), 2u);

  for (const std::string view : {"view_0", "0"}) {
    const DetectionScene side = load_detection_scene(dir, view);
    ASSERT_EQ(side.cloud.size(), 2u) << view;
    expect_point(side.cloud.points[0], world_point(0, 10, 20, 400.0));
    expect_point(side.cloud.points[1], world_point(0, 100, 50, 500.0));
    EXPECT_EQ(side.input, "view_0 raw depth");
    EXPECT_TRUE(side.viewpoint->isApprox(Eigen::Vector3d(-300, 10, 50), 1e-9));
  }
  const DetectionScene gt = load_detection_scene(dir, "view_1", true);
  ASSERT_EQ(gt.cloud.size(), 1u);
  expect_point(gt.cloud.points[0], world_point(1, 7, 9, 350.0));
  EXPECT_EQ(gt.input, "view_1 GT depth");
}

TEST(DetectionScene, PlyTakenAsItIs) {
  test::TempDir tmp;
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  cloud.normals = {{0, 0, 1}, {1, 0, 0}};
  io::write_ply(tmp / "scene.ply", cloud);
  const DetectionScene s = load_detection_scene(tmp / "scene.ply", "ignored", true);
  EXPECT_EQ(s.cloud.points, cloud.points);
  EXPECT_EQ(s.cloud.normals, cloud.normals);
  EXPECT_EQ(s.input, "scene.ply");
  EXPECT_TRUE(s.T_world_camera.isApprox(Pose::Identity()));
  EXPECT_FALSE(s.robi || s.view || s.viewpoint);
  EXPECT_FALSE(detection_truth(s).has_value());
}

TEST(DetectionScene, ErrorsNameTheFolderOrTheView) {
  test::TempDir tmp;
  const fs::path dir = write_scene(tmp.path(), 1, true);
  for (const std::string view : {"nope", "2"}) {
    try {
      load_detection_scene(dir, view);
      ADD_FAILURE() << view;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "view");
    }
  }
  try {
    load_detection_scene(tmp.path());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), tmp.path().string());
  }
  io::write_ply(tmp / "empty.ply", PointCloud{});
  EXPECT_THROW(load_detection_scene(tmp / "empty.ply"), Error);
}

TEST(DetectionScene, TruthFromTheGivenFolderOrTheScenesOwn) {
  test::TempDir tmp;
  const fs::path with = write_scene(tmp.path(), 1, true), without = write_scene(tmp.path(), 2, false);
  const DetectionScene side = load_detection_scene(with, "view_0");
  // The scene's own truth, its visibility from the scene's view (here: none known, all visible).
  const auto own = detection_truth(side);
  ASSERT_TRUE(own.has_value());
  EXPECT_EQ(own->view, "view_0");
  EXPECT_EQ(own->source, side.robi->scene_dir);
  ASSERT_EQ(own->instances.size(), 1u);
  EXPECT_EQ(own->instances[0].name, "Object_1");
  EXPECT_DOUBLE_EQ(own->instances[0].T_world_object.translation().z(), 3.0);
  EXPECT_FALSE(own->visibility_known);
  // The same folder spelled another way is still the scene's own: the scene's view counts.
  const auto same = detection_truth(side, with / ".." / with.filename());
  ASSERT_TRUE(same.has_value());
  EXPECT_EQ(same->view, "view_0");
  // Another scene's truth counts from that scene's top-centre view.
  const DetectionScene other = load_detection_scene(without, "view_0");
  EXPECT_FALSE(detection_truth(other).has_value());  // no GT_world2obj.json
  const auto borrowed = detection_truth(other, with);
  ASSERT_TRUE(borrowed.has_value());
  EXPECT_EQ(borrowed->view, "view_1");
  EXPECT_THROW(detection_truth(side, without), Error);  // asked for, but it has none
  try {
    detection_truth(side, tmp.path());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), tmp.path().string());
  }
}

}  // namespace
}  // namespace binfuse::eval
