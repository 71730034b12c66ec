#include "binfuse/core/pose.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse {
namespace {

TEST(Pose, RowMajorRoundTrip) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(10, -20, 450);
  const auto values = pose_to_row_major(p);
  EXPECT_DOUBLE_EQ(values[3], 10.0);
  EXPECT_DOUBLE_EQ(values[11], 450.0);
  EXPECT_DOUBLE_EQ(values[15], 1.0);
  const Pose q = pose_from_row_major(values, "test");
  EXPECT_LT((p.matrix() - q.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Pose, RejectsNonRigid) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0;  // scale
  EXPECT_FALSE(is_rigid(m));
  EXPECT_THROW(pose_from_matrix(m, "cam_pose"), Error);
  m = Eigen::Matrix4d::Identity();
  m(0, 0) = -1.0;  // reflection, det = -1
  EXPECT_THROW(pose_from_matrix(m, "cam_pose"), Error);
  m = Eigen::Matrix4d::Identity();
  m(3, 0) = 1.0;  // projective row
  EXPECT_THROW(pose_from_matrix(m, "cam_pose"), Error);
  m = Eigen::Matrix4d::Identity();
  m(1, 3) = std::nan("");
  EXPECT_THROW(pose_from_matrix(m, "cam_pose"), Error);
}

TEST(Pose, LookAtPointsOpticalAxisAtTarget) {
  const Pose p = look_at({0, 0, 450}, {0, 0, 0}, {0, 1, 0});
  EXPECT_TRUE(is_rigid(p.matrix()));
  const Eigen::Vector3d forward = p.linear().col(2);
  EXPECT_NEAR((forward - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  // The target is on the optical axis at distance 450.
  const Eigen::Vector3d t_cam = p.inverse() * Eigen::Vector3d(0, 0, 0);
  EXPECT_NEAR(t_cam.x(), 0.0, 1e-9);
  EXPECT_NEAR(t_cam.y(), 0.0, 1e-9);
  EXPECT_NEAR(t_cam.z(), 450.0, 1e-9);
}

}  // namespace
}  // namespace binfuse
