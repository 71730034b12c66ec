// Observation: one view ready for fusion (DESIGN.md): depth with its camera and pose, and the two
// per-pixel uncertainty maps of the paper: the geometric sigma (SPEC §5, along the optical axis,
// the direction of the projective SDF) and the inlier probability pi (SPEC §3-§4) computed from the
// stereo pattern pair.
#pragma once

#include <string>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/io/robi.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::fusion {

struct Observation {
  std::string name;
  DepthImage depth_mm;
  Camera camera;
  Pose T_world_camera = Pose::Identity();
  FloatImage sigma_mm;            // 0 / NaN = no estimate (the pixel is not fused by the PSDF)
  FloatImage inlier_probability;  // pi in [0, 1]; NaN = no confidence
  FloatImage confidence;          // C in [0, 1] the probability came from

  // Throws binfuse::Error naming `where` when a map's size differs from the depth image, pi is
  // outside [0, 1], or sigma is negative.
  void validate(const std::string& where) const;
};

struct ObservationConfig {
  stereo::ConfidenceConfig confidence;
  geometry::GeometricUncertaintyConfig geometry = [] {
    geometry::GeometricUncertaintyConfig g;
    g.direction = geometry::SigmaDirection::depth;  // F is measured along the optical axis
    return g;
  }();
};

// Builds the observation of view `view` of a ROBI scene: raw depth, confidence from the
// StereoPattern pair over the view's shift range, pi from the inlier model, geometric sigma.
// Pixels with depth but no confidence (outside the shift range or at the image border) get
// pi = NaN and are skipped by the PSDF.
Observation build_observation(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                              const ObservationConfig& config = {});

}  // namespace binfuse::fusion
