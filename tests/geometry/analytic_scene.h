// Analytic depth scenes for the geometry tests, the benchmark and the validation program: exact
// ray casting of a plane, a sphere and a box in the camera frame, and structured-light style depth
// noise (std grows as z^2: sigma_z = z^2 / (f B) * sigma_disparity) with known outliers. Header-only
// and independent of the code under test.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"

namespace binfuse::test {

// The Ensenso left camera of SPEC §2.1, scaled by s.
inline Camera ensenso_left_camera(double s = 1.0) {
  Camera c;
  c.fx = c.fy = 1083.097046 * s;
  c.cx = (379.326874 + 0.5) * s - 0.5;
  c.cy = (509.437195 + 0.5) * s - 0.5;
  c.width = static_cast<int>(std::lround(1280 * s));
  c.height = static_cast<int>(std::lround(1024 * s));
  c.scaling = s;
  return c;
}

inline Eigen::Vector3d ray_direction(const Camera& cam, int x, int y) {
  // Unnormalised so that the ray parameter t is the depth z.
  return {(x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0};
}

struct AnalyticScene {
  // Plane n . X = offset (camera frame, mm); the bin floor.
  Eigen::Vector3d plane_normal = Eigen::Vector3d(0.0, 0.25, -1.0).normalized();
  double plane_offset = -520.0;
  Eigen::Vector3d sphere_centre{40.0, -40.0, 450.0};
  double sphere_radius = 45.0;
  Eigen::Vector3d box_centre{230.0, 40.0, 470.0};
  Eigen::Vector3d box_half{40.0, 30.0, 20.0};
  Eigen::Matrix3d box_rotation =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  bool with_sphere = true;
  bool with_box = true;
};

enum SceneLabel : int32_t { kNone = 0, kPlane = 1, kSphere = 2, kBox = 3 };

struct RenderedScene {
  DepthImage depth;   // exact depth, mm
  LabelImage label;   // SceneLabel per pixel
};

inline RenderedScene render_analytic_scene(const Camera& cam, const AnalyticScene& s = {}) {
  RenderedScene out{DepthImage(cam.height, cam.width, 0.0f), LabelImage(cam.height, cam.width, kNone)};
  const double inf = std::numeric_limits<double>::infinity();
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d = ray_direction(cam, x, y);
      double best = inf;
      int32_t label = kNone;
      const double nd = s.plane_normal.dot(d);
      if (std::abs(nd) > 1e-12) {
        const double t = s.plane_offset / nd;
        if (t > 0 && t < best) { best = t; label = kPlane; }
      }
      if (s.with_sphere) {
        const double a = d.squaredNorm(), b = -2.0 * d.dot(s.sphere_centre);
        const double c = s.sphere_centre.squaredNorm() - s.sphere_radius * s.sphere_radius;
        const double disc = b * b - 4 * a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          if (t > 0 && t < best) { best = t; label = kSphere; }
        }
      }
      if (s.with_box) {
        const Eigen::Vector3d o = s.box_rotation.transpose() * (-s.box_centre);
        const Eigen::Vector3d dl = s.box_rotation.transpose() * d;
        double t0 = -inf, t1 = inf;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(dl(k)) < 1e-15) {
            if (std::abs(o(k)) > s.box_half(k)) { t0 = inf; break; }
            continue;
          }
          double ta = (-s.box_half(k) - o(k)) / dl(k), tb = (s.box_half(k) - o(k)) / dl(k);
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 <= t1 && t0 > 0 && t0 < best) { best = t0; label = kBox; }
      }
      if (label != kNone) {
        out.depth(y, x) = static_cast<float>(best);
        out.label(y, x) = label;
      }
    }
  return out;
}

struct NoiseModel {
  double focal_times_baseline = 1083.097046 * 101.1839;  // f B, px * mm
  // Disparity noise std (px) per SceneLabel (none, plane, sphere, box): "materials".
  std::array<double, 4> sigma_disparity_px{0.0, 0.06, 0.20, 0.12};
  double outlier_fraction = 0.0;  // share of valid pixels replaced by an outlier
  double outlier_min_mm = 2.0;    // outlier offset magnitude, uniform in [min, max], random sign
  double outlier_max_mm = 10.0;
};

// Noise std (mm) of a pixel of depth z and label l.
inline double depth_noise_std(const NoiseModel& m, double z, int32_t label) {
  return z * z / m.focal_times_baseline * m.sigma_disparity_px[static_cast<size_t>(label)];
}

// Adds Gaussian depth noise with std depth_noise_std() and outliers; outlier_mask (optional)
// receives 255 where an outlier was placed.
inline DepthImage add_depth_noise(const RenderedScene& scene, const NoiseModel& m, uint32_t seed,
                                  cv::Mat_<uint8_t>* outlier_mask = nullptr) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  DepthImage noisy = scene.depth.clone();
  if (outlier_mask) *outlier_mask = cv::Mat_<uint8_t>(scene.depth.rows, scene.depth.cols, uint8_t{0});
  for (int y = 0; y < noisy.rows; ++y)
    for (int x = 0; x < noisy.cols; ++x) {
      const double z = scene.depth(y, x);
      if (!(z > 0)) continue;
      double zn = z + depth_noise_std(m, z, scene.label(y, x)) * gauss(rng);
      if (m.outlier_fraction > 0 && uni(rng) < m.outlier_fraction) {
        const double mag = m.outlier_min_mm + (m.outlier_max_mm - m.outlier_min_mm) * uni(rng);
        zn = z + (uni(rng) < 0.5 ? -mag : mag);
        if (outlier_mask) (*outlier_mask)(y, x) = 255;
      }
      noisy(y, x) = static_cast<float>(zn);
    }
  return noisy;
}

}  // namespace binfuse::test
