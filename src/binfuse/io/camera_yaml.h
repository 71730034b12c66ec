// ROBI camera files (SPEC §2.1): flat-key YAML with
//   depth_unit width height fx fy cx cy baseline disparity_shift
// e.g. cam/Ensenso_LEFT.yml. Missing optional keys take the Ensenso defaults: baseline 101.1839 mm
// (the public Ensenso_DEPTH.yml lacks it in some versions), depth_unit 0.03125 mm,
// disparity_shift 0. `depth_scale` is accepted for depth_unit (the public toolkit's
// Ensenso_LEFT.yml uses it); unknown keys are ignored. An OpenCV-style "%YAML:1.0" first line is
// accepted.
#pragma once

#include <filesystem>

#include "binfuse/core/camera.h"

namespace binfuse::io {

struct CameraFile {
  Camera camera;
  double baseline_mm = 101.1839;
  double depth_unit_mm = 0.03125;
  double disparity_shift = 0.0;
};

// Throws binfuse::Error naming the file when it is missing, not YAML, lacks a required key
// (width height fx fy cx cy) or has a non-numeric / invalid value.
CameraFile read_camera_yaml(const std::filesystem::path& path);
// Writes all nine keys with round-trip precision (atomic).
void write_camera_yaml(const std::filesystem::path& path, const CameraFile& file);

}  // namespace binfuse::io
