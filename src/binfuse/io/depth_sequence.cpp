#include "binfuse/io/depth_sequence.h"

#include <fmt/format.h>

#include "binfuse/core/error.h"
#include "binfuse/io/frame_manifest.h"

namespace binfuse::io {
namespace fs = std::filesystem;

namespace {

class RobiSequence final : public DepthSequence {
 public:
  explicit RobiSequence(RobiScene scene) : scene_(std::move(scene)) {}
  size_t size() const override { return scene_.views.size(); }
  const Camera& camera() const override { return scene_.rig.left; }
  DepthFrame load(size_t index) const override {
    require(index < size(), "view index out of range", scene_.scene_dir.string(),
            "use an index below the number of views");
    return {scene_.views.at(index).name, scene_.load_depth(index),
            scene_.views.at(index).T_world_camera};
  }
  std::string description() const override {
    return fmt::format("ROBI scene {} (object {}, {} views, {}x{}, rig from {})",
                       scene_.scene_dir.string(), scene_.object_name, scene_.views.size(),
                       scene_.rig.left.width, scene_.rig.left.height, scene_.rig_source);
  }

 private:
  RobiScene scene_;
};

class ManifestSequence final : public DepthSequence {
 public:
  explicit ManifestSequence(FrameManifest manifest) : manifest_(std::move(manifest)) {}
  size_t size() const override { return manifest_.frames.size(); }
  const Camera& camera() const override { return manifest_.camera; }
  DepthFrame load(size_t index) const override {
    require(index < size(), "frame index out of range", manifest_.manifest_path.string(),
            "use an index below the number of frames");
    return {manifest_.frames[index].name, manifest_.load_depth(index), manifest_.load_pose(index)};
  }
  std::string description() const override {
    return fmt::format("frame manifest {} ({} frames, {}x{}, data root {}){}",
                       manifest_.manifest_path.string(), manifest_.frames.size(),
                       manifest_.camera.width, manifest_.camera.height,
                       manifest_.data_root.string(),
                       manifest_.description.empty() ? "" : ": " + manifest_.description);
  }

 private:
  FrameManifest manifest_;
};

}  // namespace

std::unique_ptr<DepthSequence> make_depth_sequence(const RobiScene& scene) {
  return std::make_unique<RobiSequence>(scene);
}

std::unique_ptr<DepthSequence> open_depth_sequence(const fs::path& input,
                                                   const RobiReadOptions& robi_options,
                                                   const std::optional<fs::path>& data_root) {
  require(fs::exists(input), "input does not exist", input.string(),
          "give a ROBI scene folder (<root>/<Object>/Scene_<n>) or a frame manifest .json");
  if (fs::is_directory(input)) {
    require(looks_like_robi_scene(input), "folder is not a ROBI scene (no Ensenso/list.txt)",
            input.string(),
            "give a ROBI scene folder (<root>/<Object>/Scene_<n>) or a frame manifest .json");
    return std::make_unique<RobiSequence>(read_robi_scene(input, robi_options));
  }
  require(input.extension() == ".json", "input file is not a frame manifest (.json)",
          input.string(), "give a ROBI scene folder or a frame manifest .json (docs/data-format.md)");
  ManifestReadOptions manifest_options;
  manifest_options.data_root = data_root;
  return std::make_unique<ManifestSequence>(read_frame_manifest(input, manifest_options));
}

}  // namespace binfuse::io
