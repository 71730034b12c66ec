#include "binfuse/io/camera_yaml.h"

#include <gtest/gtest.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(CameraYaml, ReadsTheRobiFlatKeys) {
  test::TempDir tmp;
  std::ofstream(tmp / "Ensenso_RIGHT.yml") << "depth_unit: 0.03125\nwidth: 1280\nheight: 1024\n"
                                              "fx: 1083.097046\nfy: 1083.097046\ncx: 735.996643\n"
                                              "cy: 509.437195\nbaseline: 101.1839\ndisparity_shift: 0\n";
  const CameraFile f = read_camera_yaml(tmp / "Ensenso_RIGHT.yml");
  EXPECT_EQ(f.camera.width, 1280);
  EXPECT_EQ(f.camera.height, 1024);
  EXPECT_EQ(f.camera.fx, 1083.097046);
  EXPECT_EQ(f.camera.fy, 1083.097046);
  EXPECT_EQ(f.camera.cx, 735.996643);
  EXPECT_EQ(f.camera.cy, 509.437195);
  EXPECT_EQ(f.baseline_mm, 101.1839);
  EXPECT_EQ(f.depth_unit_mm, 0.03125);
  EXPECT_EQ(f.disparity_shift, 0.0);
  EXPECT_EQ(f.camera.scaling, 1.0);
}

TEST(CameraYaml, OptionalKeysDefaultAndOpenCvHeaderIsAccepted) {
  test::TempDir tmp;
  // The public Ensenso_DEPTH.yml lacks baseline in some versions; OpenCV writes "%YAML:1.0".
  std::ofstream(tmp / "d.yml") << "%YAML:1.0\nwidth: 640\nheight: 512\nfx: 541.5\nfy: 541.5\n"
                                  "cx: 189.6\ncy: 254.5\n";
  const CameraFile f = read_camera_yaml(tmp / "d.yml");
  EXPECT_EQ(f.camera.width, 640);
  EXPECT_EQ(f.baseline_mm, 101.1839);
  EXPECT_EQ(f.depth_unit_mm, 0.03125);
  EXPECT_EQ(f.disparity_shift, 0.0);
}

TEST(CameraYaml, DepthScaleIsAnAliasOfDepthUnit) {
  // The public toolkit's Ensenso_LEFT.yml, verbatim keys.
  test::TempDir tmp;
  std::ofstream(tmp / "l.yml") << "depth_scale: 0.0625\nwidth: 1280\nheight: 1024\nfx: 1083.097046\n"
                                  "fy: 1083.097046\ncx: 379.326874\ncy: 509.437195\ndistortion: [0, 0]\n";
  EXPECT_EQ(read_camera_yaml(tmp / "l.yml").depth_unit_mm, 0.0625);
}

TEST(CameraYaml, RoundTripIsExact) {
  test::TempDir tmp;
  CameraFile f;
  f.camera = Camera{0.1 + 0.2, 1083.097046 / 3.0, 379.326874 / 7.0, 509.437195, 320, 256, 0.25};
  f.baseline_mm = 101.1839 / 3.0;
  f.depth_unit_mm = 0.03125;
  f.disparity_shift = -1.5;
  write_camera_yaml(tmp / "c.yml", f);
  const CameraFile g = read_camera_yaml(tmp / "c.yml");
  EXPECT_TRUE(g.camera == f.camera);
  EXPECT_EQ(g.baseline_mm, f.baseline_mm);
  EXPECT_EQ(g.depth_unit_mm, f.depth_unit_mm);
  EXPECT_EQ(g.disparity_shift, f.disparity_shift);
}

TEST(CameraYaml, BadFilesAreErrorsNamingTheFile) {
  test::TempDir tmp;
  const auto expect_error = [&](const std::string& name, const std::string& text,
                                const std::string& mention) {
    std::ofstream(tmp / name) << text;
    try {
      read_camera_yaml(tmp / name);
      ADD_FAILURE() << "no error for " << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  expect_error("no_fx.yml", "width: 10\nheight: 10\nfy: 1\ncx: 1\ncy: 1\n", "fx");
  expect_error("text_fx.yml", "width: 10\nheight: 10\nfx: big\nfy: 1\ncx: 1\ncy: 1\n", "fx");
  expect_error("frac_width.yml", "width: 10.5\nheight: 10\nfx: 1\nfy: 1\ncx: 1\ncy: 1\n", "width");
  expect_error("neg_fx.yml", "width: 10\nheight: 10\nfx: -1\nfy: 1\ncx: 1\ncy: 1\n", "focal");
  expect_error("bad_yaml.yml", "width: [10\n", "YAML");
  expect_error("list.yml", "- 1\n- 2\n", "map");
  EXPECT_THROW(read_camera_yaml(tmp / "missing.yml"), Error);
}

}  // namespace
}  // namespace binfuse::io
