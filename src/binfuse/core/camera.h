// Pinhole camera model (OpenCV convention: x right, y down, z forward; units mm and pixels).
// SPEC §2.1: the Ensenso cameras are rectified pinholes without distortion.
#pragma once

#include <Eigen/Core>
#include <string>

namespace binfuse {

struct Camera {
  double fx = 0.0;  // focal length, pixels
  double fy = 0.0;
  double cx = 0.0;  // principal point, pixels
  double cy = 0.0;
  int width = 0;   // image size, pixels
  int height = 0;
  // Image scale relative to the native sensor resolution (1 = native, 0.5 = half size). The
  // intrinsics above are already those of the scaled image; this records how they were made.
  double scaling = 1.0;

  // Pixel (u, v) of a camera-frame point with z > 0 (no rounding).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
  // Camera-frame point at depth z (along the optical axis, not along the ray) behind pixel (u, v).
  Eigen::Vector3d backproject(double u, double v, double z) const {
    return {(u - cx) / fx * z, (v - cy) / fy * z, z};
  }
  bool contains(double u, double v) const {
    return u >= -0.5 && v >= -0.5 && u < width - 0.5 && v < height - 0.5;
  }
  // The same camera for an image resized by factor s (pixel centres at integer coordinates).
  Camera scaled(double s) const;

  // Throws binfuse::Error naming `where` unless the intrinsics are usable (positive focal length
  // and size, finite values).
  void validate(const std::string& where) const;
};

bool operator==(const Camera& a, const Camera& b);

}  // namespace binfuse
