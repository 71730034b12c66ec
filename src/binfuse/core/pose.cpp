#include "binfuse/core/pose.h"

#include <Eigen/SVD>
#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse {

bool is_rigid(const Eigen::Matrix4d& m, const RigidityCheck& check) {
  if (!m.allFinite()) return false;
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) return false;
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= check.rotation_tolerance &&
         std::abs(r.determinant() - 1.0) <= check.rotation_tolerance;
}

Pose pose_from_matrix(const Eigen::Matrix4d& m, const std::string& where,
                      const RigidityCheck& check) {
  require(m.allFinite(), "pose contains a non-finite number", where,
          "write 16 finite numbers (row-major 4x4, mm)");
  require(is_rigid(m, check),
          "pose is not rigid (rotation not orthonormal, det != 1, or last row not 0 0 0 1)", where,
          "write a rigid 4x4 transform in row-major order; scale or shear is not allowed");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Pose pose = Pose::Identity();
  pose.linear() = svd.matrixU() * svd.matrixV().transpose();
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

Pose pose_from_row_major(const std::array<double, 16>& values, const std::string& where,
                         const RigidityCheck& check) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = values[static_cast<size_t>(r * 4 + c)];
  return pose_from_matrix(m, where, check);
}

std::array<double, 16> pose_to_row_major(const Pose& pose) {
  std::array<double, 16> values{};
  const Eigen::Matrix4d m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values[static_cast<size_t>(r * 4 + c)] = m(r, c);
  return values;
}

Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d down = -up;
  Eigen::Vector3d x = down.cross(z);
  if (x.norm() < 1e-9) {
    // Looking along `up`: any perpendicular image axis will do; pick a deterministic one.
    x = Eigen::Vector3d::UnitX().cross(z);
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitY().cross(z);
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose pose = Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

}  // namespace binfuse
