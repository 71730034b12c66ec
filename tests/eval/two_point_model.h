// Shared by the detection protocol tests: poses that are pure translations and a model of two
// points 20 mm apart, whose ADD error for a pure translation is the translation's length (correct
// below 0.1 d = 2 mm), so that every match in the tests can be worked out by hand.
#pragma once

#include "binfuse/core/pose.h"
#include "binfuse/pose/pose_error.h"

namespace binfuse::test {

inline Pose at(double x, double y = 0.0) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, 0.0);
  return p;
}

inline const pose::PoseErrorMetric& metric() {
  static const pose::PoseErrorMetric m({{-10, 0, 0}, {10, 0, 0}});
  return m;
}

constexpr double kDiameter = 20.0;  // correct when error < 2 mm

}  // namespace binfuse::test
