// One interface the fusion CLI uses for any depth input: a ROBI scene folder or a frame manifest.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/io/robi.h"

namespace binfuse::io {

struct DepthFrame {
  std::string name;
  DepthImage depth_mm;   // invalid = 0
  Pose T_world_camera;   // mm
};

class DepthSequence {
 public:
  virtual ~DepthSequence() = default;
  virtual size_t size() const = 0;
  virtual const Camera& camera() const = 0;
  virtual DepthFrame load(size_t index) const = 0;   // depth in mm, invalid = 0
  virtual std::string description() const = 0;
};

// A ROBI scene folder (looks_like_robi_scene) or a manifest .json file. data_root overrides a
// manifest's root (ignored for ROBI). Throws binfuse::Error naming the path when it is neither.
std::unique_ptr<DepthSequence> open_depth_sequence(
    const std::filesystem::path& robi_scene_dir_or_manifest_json, const RobiReadOptions& = {},
    const std::optional<std::filesystem::path>& data_root = std::nullopt);

// The depth frames of an already read ROBI scene (a copy of its view list; no file is read again).
std::unique_ptr<DepthSequence> make_depth_sequence(const RobiScene& scene);

}  // namespace binfuse::io
