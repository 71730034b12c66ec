// A generic frame manifest (JSON) for any RGB-D / depth sequence that is not in the ROBI layout
// (docs/data-format.md): intrinsics, depth scale, validity range, pose convention and unit, and a
// list of frames {depth image, pose file or inline matrix}. Example:
// data/manifests/7scenes-frames-150-199.json.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"

namespace binfuse::io {

enum class PoseConvention { T_world_camera, T_camera_world };
enum class PoseUnit { millimetre, metre };

struct ManifestFrame {
  std::string name;                                  // "frame-000150" (default: depth file stem)
  std::filesystem::path depth_path;                  // resolved (absolute or relative to cwd)
  std::optional<std::filesystem::path> pose_path;    // text file with 16 numbers (row-major 4x4)
  std::optional<std::array<double, 16>> pose_inline; // or 16 numbers in the manifest
};

struct FrameManifest {
  std::filesystem::path manifest_path;
  std::filesystem::path data_root;       // the folder the frame paths were resolved against
  std::string description;
  Camera camera;                         // intrinsics of the depth images
  double depth_scale_mm_per_unit = 1.0;  // PNG value x this = mm
  double depth_min_mm = 0.0;             // depths outside [min, max] are invalid (set to 0)
  double depth_max_mm = 1e9;
  std::vector<int> invalid_raw_values;   // raw PNG values that mean "no depth" besides 0 (e.g. 65535)
  PoseConvention pose_convention = PoseConvention::T_world_camera;
  PoseUnit pose_unit = PoseUnit::millimetre;
  // Largest accepted |R^T R - I| and |det R - 1| of a pose's rotation; rotations within it are
  // re-orthonormalised (SVD). 7-Scenes poses deviate by about 1.6e-4, so its manifest uses 1e-3.
  double pose_rotation_tolerance = 1e-4;
  std::vector<ManifestFrame> frames;

  // The frame's depth in mm (invalid = 0), validated size == camera size.
  DepthImage load_depth(size_t frame) const;
  // The frame's T_world_camera in mm (converted from the manifest's convention and unit).
  Pose load_pose(size_t frame) const;
};

struct ManifestReadOptions {
  // Overrides the manifest's "root" (the command line's --data-root): frame paths are relative to it.
  std::optional<std::filesystem::path> data_root;
};

// Parses and validates the manifest; checks that every depth and pose file exists and that no two
// frames have the same name. Throws binfuse::Error naming the manifest (and the key or frame) on
// any problem.
FrameManifest read_frame_manifest(const std::filesystem::path& path,
                                  const ManifestReadOptions& options = {});

// Reads a pose text file: 16 whitespace-separated numbers, row-major 4x4 (7-Scenes .pose.txt).
// Returns the raw numbers (no unit or convention applied). Error naming the file otherwise.
std::array<double, 16> read_pose_text_file(const std::filesystem::path& path);

}  // namespace binfuse::io
