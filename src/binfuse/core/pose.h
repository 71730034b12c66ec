// Rigid poses. A pose T_world_camera maps camera coordinates into the world (SPEC, units mm).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace binfuse {

using Pose = Eigen::Isometry3d;

// Tolerances for accepting a 4x4 matrix as rigid: |R^T R - I| and |det R - 1| below
// rotation_tolerance, last row (0 0 0 1) within 1e-9.
struct RigidityCheck {
  double rotation_tolerance = 1e-4;
};

// True when m is a rigid transform (orthonormal rotation with det +1, last row 0 0 0 1, finite).
bool is_rigid(const Eigen::Matrix4d& m, const RigidityCheck& check = {});

// Builds a pose from 16 numbers in row-major order. Throws binfuse::Error naming `where` when the
// matrix is not rigid, and re-orthonormalises the rotation (SVD) when it is rigid within tolerance,
// so that rounding in text files does not accumulate.
Pose pose_from_row_major(const std::array<double, 16>& values, const std::string& where,
                         const RigidityCheck& check = {});
std::array<double, 16> pose_to_row_major(const Pose& pose);

// Builds a pose from a 4x4 matrix with the same checks as pose_from_row_major.
Pose pose_from_matrix(const Eigen::Matrix4d& m, const std::string& where,
                      const RigidityCheck& check = {});

// Camera pose looking from `eye` at `target`, with image "up" (−y of the camera) as close to `up`
// as possible. OpenCV camera frame: z forward, x right, y down.
Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
             const Eigen::Vector3d& up = Eigen::Vector3d::UnitY());

}  // namespace binfuse
