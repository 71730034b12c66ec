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

// Push-style observations (issue 14): a frame given as arrays, from any source. The ROBI reader
// below is an adapter over these; nothing here reads a file.

// One frame of an active stereo sensor: the depth map of the left camera and the stereo pattern pair
// (projector on, rectified) it was computed from.
struct StereoFrame {
  std::string name;             // for messages and the observation (may be empty)
  DepthImage depth_mm;          // left camera, mm (0 / NaN = no depth)
  Pose T_world_camera = Pose::Identity();  // of the left camera, mm
  GrayImage left, right;        // the pattern pair, each the size of the depth map
};

// The photometric half of an observation: C (SPEC §3) over the frame's shift range and pi from the
// inlier model (SPEC §4). NaN where a depth pixel has no confidence (outside the shift range, at the
// image border) or no depth; all NaN when no pixel has a depth. Throws binfuse::Error naming
// `where` when the images, depth and rig do not fit together.
struct InlierMaps {
  FloatImage confidence;
  FloatImage inlier_probability;
};
InlierMaps inlier_maps_from_stereo(const DepthImage& depth_mm, const GrayImage& left, const GrayImage& right,
                                   const StereoRig& rig, const stereo::InlierModel& model,
                                   const stereo::ConfidenceConfig& config, const std::string& where);

// The observation of a stereo frame: raw depth, confidence from the pattern pair, pi from the inlier
// model, geometric sigma (config.geometry) from the depth; camera = rig.left. Throws binfuse::Error
// (naming the frame) for mismatched sizes, an unusable rig or a non-rigid pose.
Observation build_observation(const StereoFrame& frame, const StereoRig& rig, const stereo::InlierModel& model,
                              const ObservationConfig& config = {});

// The observation of a depth map with ready-made uncertainty maps: an empty sigma_mm is computed
// (geometric sigma, config.geometry); an empty inlier_probability stays empty (TSDF and the
// psdf-const-pi variant need none). Throws binfuse::Error (naming `name`) for mismatched sizes,
// pi outside [0, 1], negative sigma, an unusable camera or a non-rigid pose.
Observation build_observation(std::string name, DepthImage depth_mm, const Camera& camera, const Pose& T_world_camera,
                              FloatImage sigma_mm = {}, FloatImage inlier_probability = {},
                              const ObservationConfig& config = {});

// Builds the observation of view `view` of a ROBI scene: raw depth, confidence from the
// StereoPattern pair over the view's shift range, pi from the inlier model, geometric sigma.
// Pixels with depth but no confidence (outside the shift range or at the image border) get
// pi = NaN and are skipped by the PSDF. An adapter: it loads the view's files and calls the
// StereoFrame overload.
Observation build_observation(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                              const ObservationConfig& config = {});

}  // namespace binfuse::fusion
