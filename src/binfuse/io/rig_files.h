// The stereo rig of a depth map from camera files (SPEC §2.1): a ROBI camera folder, or one camera
// YAML for the left camera with an optional one for the right (used by the photometric confidence,
// SPEC §3, on inputs that are not whole ROBI scenes).
#pragma once

#include <filesystem>

#include "binfuse/core/stereo_rig.h"

namespace binfuse::io {

// camera: a folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml (read_rig_from_camera_dir), or one camera
// YAML for the left camera; the right camera then comes from right_camera, or is the left one
// (same principal point) when right_camera is empty. Throws binfuse::Error naming the file.
StereoRig read_rig(const std::filesystem::path& camera, const std::filesystem::path& right_camera);

}  // namespace binfuse::io
