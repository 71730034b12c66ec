// The ROBI dataset layout (SPEC §2.1), read as-is and written by the simulator (SPEC §11):
//   <root>/<Object>/Scene_<n>/GT_world2obj.json
//   <root>/<Object>/Scene_<n>/Ensenso/list.txt
//   <root>/<Object>/Scene_<n>/Ensenso/Depth/DEPTH_<view>.{png,json}
//   <root>/<Object>/Scene_<n>/Ensenso/StereoPattern/{LEFT,RIGHT}_<view>.{bmp,json}
//   <root>/<Object>/Scene_<n>/Ensenso/Stereo/{LEFT,RIGHT}_<view>.{bmp,json}
//   <root>/<Object>/Scene_<n>/GT_Depth_Raw/DEPTH_<view>.{png,json}
//   <root>/cam/Ensenso_{LEFT,RIGHT,DEPTH}.yml,  <root>/Object_models/<Object>.stl
// All poses are 4x4 row-major in mm; cam_pose is the camera's pose in the world (T_world_camera).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/core/stereo_rig.h"

namespace binfuse::io {

struct RobiView {
  std::string name;                    // "view_0"
  Pose T_world_camera;                 // from Depth/DEPTH_<view>.json cam_pose (left camera), mm
  std::optional<Pose> T_world_right;   // from StereoPattern/RIGHT_<view>.json (else Stereo/) when present
  bool has_pattern = false, has_stereo = false, has_gt_depth = false;
  // The GT depth file's view name (GT_Depth_Raw/DEPTH_<gt_depth_name>.png): normally `name`, but
  // matched by camera pose when the GT views are numbered on their own (see read_robi_scene).
  std::string gt_depth_name;
};

struct RobiScene {
  std::filesystem::path scene_dir;     // .../<Object>/Scene_<n> (absolute)
  std::filesystem::path dataset_root;  // scene_dir/../..
  std::string object_name;             // <Object>
  StereoRig rig;                       // from <root>/cam/Ensenso_{LEFT,RIGHT,DEPTH}.yml or camera_dir or built-in defaults
  std::string rig_source;              // which files (or "built-in Ensenso defaults")
  std::vector<RobiView> views;         // in list.txt order
  std::map<std::string, Pose> objects; // GT_world2obj.json ("Object_1" -> T_world_object)
  std::filesystem::path gt_depth_dir;  // scene_dir/GT_Depth_Raw (or GT_Depth, older naming)

  // Paths of a view's files (they may not exist).
  std::filesystem::path depth_path(size_t view) const;     // Ensenso/Depth/DEPTH_<v>.png
  std::filesystem::path gt_depth_path(size_t view) const;  // GT_Depth_Raw/DEPTH_<gt_depth_name>.png
  std::filesystem::path pattern_path(size_t view, bool right) const;  // StereoPattern/{LEFT,RIGHT}_<v>.bmp
  std::filesystem::path stereo_path(size_t view, bool right) const;   // Stereo/{LEFT,RIGHT}_<v>.bmp

  DepthImage load_depth(size_t view) const;     // mm, validated size == rig.left size
  DepthImage load_gt_depth(size_t view) const;  // GT_Depth_Raw; Error if absent
  std::pair<GrayImage, GrayImage> load_pattern_pair(size_t view) const;  // StereoPattern L,R
  std::pair<GrayImage, GrayImage> load_stereo_pair(size_t view) const;   // Stereo (projector off)
  std::filesystem::path object_model_path() const;  // <root>/Object_models/<Object>.stl (may not exist)
};

struct RobiReadOptions {
  // Camera files folder used when <root>/cam/ has none (SPEC §2.1 order: <root>/cam/, then this,
  // then the built-in Ensenso values).
  std::optional<std::filesystem::path> camera_dir;
};

// Reads list.txt, every view's poses, GT_world2obj.json (optional) and the camera files, and
// assigns GT depth files to views: the same-named GT_Depth_Raw/DEPTH_<view>.png when its cam_pose
// is the view's (or it has no .json), else the GT file whose cam_pose is the view's (1 mm, 1e-3),
// since some public scenes number their GT views separately. Image
// files are only checked for existence here and read by the load_* functions. Throws
// binfuse::Error naming the file for a missing list.txt / depth PNG / depth JSON, bad JSON, a
// non-rigid pose or an empty list.
RobiScene read_robi_scene(const std::filesystem::path& scene_dir, const RobiReadOptions& = {});
// True when dir/Ensenso/list.txt exists.
bool looks_like_robi_scene(const std::filesystem::path& dir);

// "Object_<k>": object k's name in GT_world2obj.json, the visibility files and the evaluation's
// per-instance results.
std::string object_name(int label);
// k of "Object_<k>" (the number after the last '_'); -1 when there is none.
int object_label(const std::string& name);
// The view names of list.txt, in order, as read_robi_scene reads them (and with its errors),
// without reading the views or the cameras (no warning is logged).
std::vector<std::string> read_robi_view_names(const std::filesystem::path& scene_dir);

// Reads <dir>/Ensenso_{LEFT,RIGHT,DEPTH}.yml into a rig. DEPTH is optional and supplies
// depth_unit, baseline and disparity_shift when present. RIGHT is optional (some toolkit versions
// lack it): the right camera is then the left one with the built-in Ensenso principal point
// offset, with a warning. Throws binfuse::Error when LEFT is missing or any file is invalid.
StereoRig read_rig_from_camera_dir(const std::filesystem::path& dir);

// A writer for the simulator: creates the layout; each write_* call writes one file atomically.
// With overwrite = false an existing non-empty scene folder is an Error; with overwrite = true an
// existing scene folder may be replaced, but only when it looks like a ROBI scene or is empty (an
// unrelated folder is never deleted). The scene is written into a staging folder beside it,
// <object>/.Scene_<n>.partial-<pid>, and finish() publishes it: list.txt, then two renames (the
// old scene aside to .Scene_<n>.old-<pid>, the new one in) and the old one removed. So the folder
// Scene_<n> is always the old scene or the new one, complete (issue 16 item 2): a writer that
// throws or is destroyed unfinished removes its staging folder, and the next writer of the scene
// removes what a killed process left (its staging folder; an old scene set aside but not yet
// replaced is put back).
class RobiWriter {
 public:
  RobiWriter(std::filesystem::path dataset_root, std::string object_name, int scene_number,
             bool overwrite);
  void write_cameras(const StereoRig&);             // <root>/cam/*.yml
  // Empty pattern / stereo images are skipped; the depth image must not be empty. Sizes are
  // checked against the rig of write_cameras (when it was called); depth is stored with the rig's
  // depth_unit_mm (0.03125 before write_cameras).
  void write_view(const std::string& name, const Pose& T_world_left, const Pose& T_world_right,
                  const DepthImage& depth_mm, const GrayImage& pattern_l, const GrayImage& pattern_r,
                  const GrayImage& stereo_l, const GrayImage& stereo_r);
  void write_gt_depth(const std::string& name, const Pose& T_world_left, const DepthImage& depth_mm);
  void write_objects(const std::map<std::string, Pose>&);                   // GT_world2obj.json
  ~RobiWriter();  // unfinished: removes the staging folder (the old scene stays)
  RobiWriter(const RobiWriter&) = delete;
  RobiWriter& operator=(const RobiWriter&) = delete;
  void finish();  // writes list.txt (views in write order), then publishes the scene (above)
  // Where the scene's files go: the staging folder until finish(), Scene_<n> after it.
  std::filesystem::path scene_dir() const;

 private:
  std::filesystem::path root_;
  std::string object_name_;
  std::filesystem::path final_dir_;
  std::filesystem::path scene_dir_;  // staging, then final_dir_
  bool finished_ = false;
  std::optional<StereoRig> rig_;
  std::vector<std::string> views_;
};

}  // namespace binfuse::io
