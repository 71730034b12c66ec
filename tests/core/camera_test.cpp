#include "binfuse/core/camera.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/core/stereo_rig.h"

namespace binfuse {
namespace {

TEST(Camera, ProjectBackprojectRoundTrip) {
  const Camera cam{500.0, 510.0, 320.0, 240.0, 640, 480, 1.0};
  const Eigen::Vector3d p(12.0, -30.0, 450.0);
  const Eigen::Vector2d uv = cam.project(p);
  EXPECT_NEAR(uv.x(), 500.0 * 12.0 / 450.0 + 320.0, 1e-12);
  EXPECT_NEAR(uv.y(), 510.0 * -30.0 / 450.0 + 240.0, 1e-12);
  const Eigen::Vector3d q = cam.backproject(uv.x(), uv.y(), 450.0);
  EXPECT_NEAR((p - q).norm(), 0.0, 1e-9);
}

TEST(Camera, ScaledKeepsPixelCentres) {
  const Camera cam{1000.0, 1000.0, 639.5, 511.5, 1280, 1024, 1.0};
  const Camera half = cam.scaled(0.5);
  EXPECT_EQ(half.width, 640);
  EXPECT_EQ(half.height, 512);
  EXPECT_DOUBLE_EQ(half.fx, 500.0);
  // The image centre stays the image centre.
  EXPECT_DOUBLE_EQ(half.cx, 319.5);
  EXPECT_DOUBLE_EQ(half.scaling, 0.5);
  EXPECT_THROW(cam.scaled(0.0), Error);
  EXPECT_THROW(cam.scaled(-1.0), Error);
}

TEST(Camera, ValidateRejectsNonsense) {
  Camera cam{0.0, 1.0, 1.0, 1.0, 10, 10, 1.0};
  EXPECT_THROW(cam.validate("cam.yml"), Error);
  cam.fx = 1.0;
  cam.width = 0;
  EXPECT_THROW(cam.validate("cam.yml"), Error);
  cam.width = 10;
  EXPECT_NO_THROW(cam.validate("cam.yml"));
}

TEST(StereoRig, ShiftDepthConversionMatchesSpecFormula) {
  const StereoRig rig = StereoRig::ensenso_default();
  const double z = 450.0;
  // SPEC §2.1: x_r = x_l - f B / Z + (cx_r - cx_l).
  const double x_l = 600.0;
  const double x_r = x_l - 1083.097046 * 101.1839 / z + (735.996643 - 379.326874);
  EXPECT_NEAR(rig.right_column(x_l, z), x_r, 1e-9);
  EXPECT_NEAR(rig.shift_from_depth(z), x_l - x_r, 1e-9);
  EXPECT_NEAR(rig.depth_from_shift(rig.shift_from_depth(z)), z, 1e-9);
  // At 450 mm the Ensenso shift is negative: f B / Z = 243.5 < cx_r - cx_l = 356.7.
  EXPECT_LT(rig.shift_from_depth(z), 0.0);
  EXPECT_EQ(rig.depth_from_shift(-400.0), 0.0);
}

}  // namespace
}  // namespace binfuse
