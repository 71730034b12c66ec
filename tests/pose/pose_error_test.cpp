// ADD and ADD-S on hand-built cases.
#include "binfuse/pose/pose_error.h"

#include <gtest/gtest.h>

#include <numbers>

#include "binfuse/core/error.h"

namespace binfuse::pose {
namespace {

Pose rot(double angle, const Eigen::Vector3d& axis) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return p;
}

// Points on a closed cylinder surface (radius 10, height 40, axis z): rings every 2 degrees.
std::vector<Eigen::Vector3f> cylinder() {
  std::vector<Eigen::Vector3f> pts;
  for (int k = 0; k <= 20; ++k)
    for (int a = 0; a < 180; ++a) {
      const double t = a * 2.0 * std::numbers::pi / 180.0;
      pts.emplace_back(static_cast<float>(10 * std::cos(t)), static_cast<float>(10 * std::sin(t)),
                       static_cast<float>(-20 + 2 * k));
    }
  return pts;
}

TEST(PoseError, AddOfATranslationIsItsLength) {
  PoseErrorMetric m({{0, 0, 0}, {10, 0, 0}, {0, 5, 3}});
  Pose est = Pose::Identity();
  est.translation() = Eigen::Vector3d(3, 4, 0);
  EXPECT_NEAR(m.add(est, Pose::Identity()), 5.0, 1e-12);
  EXPECT_NEAR(m.add(Pose::Identity(), Pose::Identity()), 0.0, 1e-12);
}

TEST(PoseError, AddOfARotationHandComputed) {
  // 180 degrees about z: (10, 0, 0) moves 20, (0, 0, 0) stays, (0, 5, 3) moves 10 -> mean 10.
  PoseErrorMetric m({{0, 0, 0}, {10, 0, 0}, {0, 5, 3}});
  EXPECT_NEAR(m.add(rot(std::numbers::pi, Eigen::Vector3d::UnitZ()), Pose::Identity()), 10.0, 1e-9);
}

TEST(PoseError, SymmetricCylinderRotatedAboutItsAxisHasAddSNearZero) {
  PoseErrorMetric m(cylinder());
  Pose truth = Pose::Identity();
  truth.translation() = Eigen::Vector3d(100, 50, 300);
  const Pose est = truth * rot(40.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ());  // about its axis
  EXPECT_LT(m.add_s(est, truth), 0.01);   // rings are every 2 deg: the points land on points
  EXPECT_GT(m.add(est, truth), 6.0);      // ADD sees a 40 deg turn: 2 * 10 * sin(20 deg) = 6.84
  EXPECT_NEAR(m.add(est, truth), 2 * 10 * std::sin(20.0 * std::numbers::pi / 180.0), 1e-4);
  // Tilting the axis is not a symmetry: ADD-S grows.
  const Pose tilted = truth * rot(0.5, Eigen::Vector3d::UnitX());
  EXPECT_GT(m.add_s(tilted, truth), 1.0);
  EXPECT_TRUE(pose_is_correct(m.add_s(est, truth), 44.7));
  EXPECT_FALSE(pose_is_correct(m.add(est, truth), 44.7));
}

TEST(PoseError, AddSIsBelowAdd) {
  PoseErrorMetric m(cylinder());
  Pose est = rot(0.2, Eigen::Vector3d(1, 1, 0).normalized());
  est.translation() = Eigen::Vector3d(1, 2, 3);
  EXPECT_LE(m.add_s(est, Pose::Identity()), m.add(est, Pose::Identity()) + 1e-9);
}

TEST(PoseError, EmptyModelIsAnError) { EXPECT_THROW(PoseErrorMetric({}), Error); }

}  // namespace
}  // namespace binfuse::pose
