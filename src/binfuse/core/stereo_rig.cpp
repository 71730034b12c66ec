#include "binfuse/core/stereo_rig.h"

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse {

StereoRig StereoRig::scaled(double s) const {
  StereoRig r = *this;
  r.left = left.scaled(s);
  r.right = right.scaled(s);
  r.disparity_shift = disparity_shift * s;
  return r;
}

StereoRig StereoRig::ensenso_default() {
  StereoRig r;
  r.left = Camera{1083.097046, 1083.097046, 379.326874, 509.437195, 1280, 1024, 1.0};
  r.right = r.left;
  r.right.cx = 735.996643;
  r.baseline_mm = 101.1839;
  r.depth_unit_mm = 0.03125;
  r.disparity_shift = 0.0;
  return r;
}

void StereoRig::validate(const std::string& where) const {
  left.validate(where + " (left camera)");
  right.validate(where + " (right camera)");
  require(std::isfinite(baseline_mm) && baseline_mm > 0.0, "baseline must be positive", where,
          "set baseline (mm) in the camera file; the Ensenso default is 101.1839");
  require(std::isfinite(depth_unit_mm) && depth_unit_mm > 0.0, "depth_unit must be positive",
          where, "set depth_unit (mm per PNG unit) in the camera file; ROBI uses 0.03125");
  require(left.width == right.width && left.height == right.height,
          "left and right images must have the same size", where,
          "check width and height of both camera files");
}

}  // namespace binfuse
