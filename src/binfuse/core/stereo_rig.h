// Rectified stereo rig with different principal points (SPEC §2.1).
// For a left pixel x_l at depth Z the right pixel is x_r = x_l - f B / Z + (cx_r - cx_l); stereo
// hypotheses are integer shifts s = x_l - x_r = f B / Z - (cx_r - cx_l), which can be negative.
#pragma once

#include "binfuse/core/camera.h"

namespace binfuse {

struct StereoRig {
  Camera left;
  Camera right;
  double baseline_mm = 101.1839;   // SPEC §2.1 default (Ensenso)
  double depth_unit_mm = 0.03125;  // ROBI depth PNG value x depth_unit_mm = mm
  double disparity_shift = 0.0;    // the camera file's disparity_shift (0 for ROBI)

  // Principal point offset cx_r - cx_l, pixels.
  double principal_offset() const { return right.cx - left.cx; }
  // Shift s = x_l - x_r of a left pixel at depth z_mm (z > 0).
  double shift_from_depth(double z_mm) const {
    return left.fx * baseline_mm / z_mm - principal_offset() + disparity_shift;
  }
  // Depth in mm for shift s; returns 0 when the shift corresponds to no positive depth.
  double depth_from_shift(double shift) const {
    const double disparity = shift + principal_offset() - disparity_shift;
    return disparity > 0.0 ? left.fx * baseline_mm / disparity : 0.0;
  }
  // Right-image column of left pixel x_l at depth z_mm.
  double right_column(double x_left, double z_mm) const {
    return x_left - shift_from_depth(z_mm);
  }

  // The rig of images resized by factor s.
  StereoRig scaled(double s) const;
  // The built-in Ensenso values of SPEC §2.1 (1280x1024, fx = fy = 1083.097046, ...).
  static StereoRig ensenso_default();
  void validate(const std::string& where) const;
};

}  // namespace binfuse
