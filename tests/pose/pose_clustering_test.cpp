// Pose clustering: near-equal poses merge, distinct ones stay apart; rotation averaging across
// the quaternion sign flip.
#include "binfuse/pose/pose_clustering.h"

#include <gtest/gtest.h>

#include <numbers>

namespace binfuse::pose {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Pose make_pose(double angle_deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

TEST(RotationAverage, AcrossTheQuaternionSignFlip) {
  // +-10 degrees about z, the second given as its negated quaternion: the mean is the identity.
  // Averaging without sign alignment would cancel the two (sum ~ 0).
  Eigen::Quaterniond a(Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond b(Eigen::AngleAxisd(-10 * kDeg, Eigen::Vector3d::UnitZ()));
  b.coeffs() = -b.coeffs();
  const std::vector<Eigen::Quaterniond> qs = {a, b};
  const std::vector<double> w = {1.0, 1.0};
  const Eigen::Quaterniond m = average_rotation(qs, w);
  EXPECT_NEAR(m.norm(), 1.0, 1e-12);
  EXPECT_LT(rotation_angle(m.toRotationMatrix(), Eigen::Matrix3d::Identity()), 1e-9);
  // Weighted 3:1 of 0 and 8 degrees about x (one sign-flipped): about 2 degrees (exact: the
  // normalised chord mean, within 0.01 degree here).
  Eigen::Quaterniond c(Eigen::AngleAxisd(8 * kDeg, Eigen::Vector3d::UnitX()));
  c.coeffs() = -c.coeffs();
  const std::vector<Eigen::Quaterniond> qs2 = {Eigen::Quaterniond::Identity(), c};
  const std::vector<double> w2 = {3.0, 1.0};
  const Eigen::AngleAxisd aa(average_rotation(qs2, w2));
  EXPECT_NEAR(std::abs(aa.angle()) / kDeg, 2.0, 0.01);
}

TEST(PoseClustering, MergesNearEqualAndKeepsDistinct) {
  const Eigen::Vector3d centre(0, 0, 0);
  std::vector<VotedPose> poses = {
      {make_pose(0, Eigen::Vector3d::UnitZ(), {0, 0, 0}), 10.0f},
      {make_pose(5, Eigen::Vector3d::UnitZ(), {1, 0, 0}), 6.0f},    // near the first: merges
      {make_pose(20, Eigen::Vector3d::UnitZ(), {0, 0, 0}), 8.0f},   // 20 deg away: own cluster
      {make_pose(0, Eigen::Vector3d::UnitZ(), {30, 0, 0}), 3.0f},   // 30 mm away: own cluster
      {make_pose(-4, Eigen::Vector3d::UnitZ(), {-1, 0, 0}), 4.0f},  // merges with the first
  };
  PoseClusteringConfig cc;
  cc.max_translation_mm = 5.0;
  cc.max_rotation_deg = 12.0;
  const auto clusters = cluster_poses(poses, centre, cc);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_DOUBLE_EQ(clusters[0].score, 20.0);
  EXPECT_EQ(clusters[0].size, 3);
  EXPECT_FLOAT_EQ(clusters[0].best_votes, 10.0f);
  // Weighted mean: angle (0*10 + 5*6 - 4*4) / 20 = 0.7 deg; translation (0 + 6 - 4) / 20 = 0.1 mm.
  const Eigen::AngleAxisd aa(clusters[0].T_scene_model.linear());
  EXPECT_NEAR(aa.angle() * (aa.axis().z() > 0 ? 1 : -1) / kDeg, 0.7, 0.01);
  EXPECT_NEAR(clusters[0].T_scene_model.translation().x(), 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(clusters[1].score, 8.0);
  EXPECT_DOUBLE_EQ(clusters[2].score, 3.0);
}

TEST(PoseClustering, TranslationIsComparedAtTheModelCentre) {
  // Two poses with the same rotation error of 10 deg about an origin 100 mm from the model
  // centre: their origins coincide but the model centres are 17 mm apart -> not merged.
  const Eigen::Vector3d centre(100, 0, 0);
  std::vector<VotedPose> poses = {{make_pose(0, Eigen::Vector3d::UnitZ(), {0, 0, 0}), 5.0f},
                                  {make_pose(10, Eigen::Vector3d::UnitZ(), {0, 0, 0}), 4.0f}};
  PoseClusteringConfig cc;
  cc.max_translation_mm = 5.0;
  EXPECT_EQ(cluster_poses(poses, centre, cc).size(), 2u);
  EXPECT_EQ(cluster_poses(poses, Eigen::Vector3d::Zero(), cc).size(), 1u);
}

}  // namespace
}  // namespace binfuse::pose
