// read_rig from one camera YAML (the right camera the left one, or its own file) against the
// values written into the files here.
#include "binfuse/io/rig_files.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/io/camera_yaml.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

CameraFile camera(double cx) {
  CameraFile f;
  f.camera.fx = f.camera.fy = 1000.0;
  f.camera.cx = cx;
  f.camera.cy = 120.0;
  f.camera.width = 320;
  f.camera.height = 240;
  f.baseline_mm = 80.0;
  f.depth_unit_mm = 0.05;
  f.disparity_shift = 2.0;
  return f;
}

TEST(RigFiles, OneYamlGivesBothCamerasAndTheRightYamlItsOwn) {
  test::TempDir dir;
  write_camera_yaml(dir / "left.yml", camera(160.0));
  write_camera_yaml(dir / "right.yml", camera(150.0));
  const StereoRig same = read_rig(dir / "left.yml", "");
  EXPECT_DOUBLE_EQ(same.left.cx, 160.0);
  EXPECT_DOUBLE_EQ(same.right.cx, 160.0);
  EXPECT_DOUBLE_EQ(same.baseline_mm, 80.0);
  EXPECT_DOUBLE_EQ(same.depth_unit_mm, 0.05);
  EXPECT_DOUBLE_EQ(same.disparity_shift, 2.0);
  const StereoRig two = read_rig(dir / "left.yml", dir / "right.yml");
  EXPECT_DOUBLE_EQ(two.left.cx, 160.0);
  EXPECT_DOUBLE_EQ(two.right.cx, 150.0);
  EXPECT_THROW(read_rig(dir / "missing.yml", ""), Error);
}

}  // namespace
}  // namespace binfuse::io
