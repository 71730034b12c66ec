#include "binfuse/io/robi.h"

#include <spdlog/spdlog.h>
#include <unistd.h>


#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/camera_yaml.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/json_util.h"

namespace binfuse::io {
namespace fs = std::filesystem;

namespace {

constexpr const char* kEnsenso = "Ensenso";

Pose read_cam_pose(const fs::path& json_path) {
  const nlohmann::json j = read_json_file(json_path);
  require(j.is_object() && j.contains("cam_pose"), "JSON file has no key 'cam_pose'",
          json_path.string(), "write {\"cam_pose\": [16 numbers, row-major 4x4, mm]}");
  return pose_from_json(j["cam_pose"], json_path.string() + " (cam_pose)");
}

void write_cam_pose(const fs::path& json_path, const Pose& pose) {
  nlohmann::json j;
  j["cam_pose"] = pose_to_json(pose);
  write_json_file(json_path, j);
}

std::vector<std::string> read_view_list(const fs::path& list_path) {
  const std::string text = read_file_bytes(list_path, "view list");
  std::vector<std::string> names;
  std::istringstream lines(text);
  std::string line;
  std::set<std::string> seen;
  while (std::getline(lines, line)) {
    // Trim spaces, tabs and the '\r' of files written on Windows.
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    std::string name = line.substr(first, last - first + 1);
    require(name.find_first_of("/\\") == std::string::npos,
            "view name '" + name + "' contains a path separator", list_path.string(),
            "list.txt holds one view name per line, e.g. view_0");
    // File names are built from it (DEPTH_<view>.png): a name the file system cannot hold, or one
    // with control bytes, is a broken list (found by fuzzing: a 5 kB line made fs::exists throw).
    require(name.size() <= 200 && std::none_of(name.begin(), name.end(), [](char c) {
              return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
            }),
            "a view name in the list is longer than 200 characters or holds control characters", list_path.string(),
            "list.txt holds one view name per line, e.g. view_0");
    require(seen.insert(name).second, "view '" + name + "' is listed twice", list_path.string(),
            "remove the duplicate line");
    names.push_back(std::move(name));
  }
  require(!names.empty(), "view list is empty", list_path.string(),
          "list.txt must name at least one view (view_0, ...)");
  return names;
}

bool same_pose(const Pose& a, const Pose& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-6;
}

// The same camera placement within what re-reading a robot pose gives: 1 mm, 1e-3 in rotation.
bool same_viewpoint(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm() < 1.0 &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() < 1e-3;
}

// Assigns GT depth files to views. The SPEC layout names them like the views
// (GT_Depth_Raw/DEPTH_<view>.png), but the public toolkit documents scenes whose GT views are
// numbered on their own (GT view_0 = Ensenso view_71, ...). So a same-named file is used when its
// cam_pose is the view's; otherwise the GT file with the view's pose is looked for; a GT file
// without .json is trusted by name. Folder: GT_Depth_Raw, or GT_Depth (older naming).
void match_gt_depth(RobiScene& scene) {
  scene.gt_depth_dir = scene.scene_dir / "GT_Depth_Raw";
  if (!fs::is_directory(scene.gt_depth_dir) && fs::is_directory(scene.scene_dir / "GT_Depth"))
    scene.gt_depth_dir = scene.scene_dir / "GT_Depth";
  if (!fs::is_directory(scene.gt_depth_dir)) return;
  struct GtFile {
    std::string name;
    std::optional<Pose> pose;
  };
  std::vector<GtFile> files;
  std::map<std::string, size_t> by_name;
  for (const auto& entry : fs::directory_iterator(scene.gt_depth_dir)) {
    const std::string file = entry.path().filename().string();
    if (entry.path().extension() != ".png" || file.rfind("DEPTH_", 0) != 0) continue;
    GtFile gt;
    gt.name = entry.path().stem().string().substr(6);
    const fs::path json = entry.path().parent_path() / ("DEPTH_" + gt.name + ".json");
    if (fs::exists(json)) gt.pose = read_cam_pose(json);
    by_name[gt.name] = files.size();
    files.push_back(std::move(gt));
  }
  for (RobiView& view : scene.views) {
    const auto same_name = by_name.find(view.name);
    const GtFile* match = nullptr;
    if (same_name != by_name.end()) {
      const GtFile& gt = files[same_name->second];
      if (!gt.pose || same_viewpoint(*gt.pose, view.T_world_camera)) match = &gt;
    }
    if (match == nullptr)
      for (const GtFile& gt : files)
        if (gt.pose && same_viewpoint(*gt.pose, view.T_world_camera)) {
          match = &gt;
          break;
        }
    if (match == nullptr && same_name != by_name.end())
      spdlog::warn("{}: its cam_pose is not that of view {} and no GT depth has that view's pose; "
                   "the view has no GT depth",
                   (scene.gt_depth_dir / ("DEPTH_" + view.name + ".json")).string(), view.name);
    if (match == nullptr) continue;
    view.has_gt_depth = true;
    view.gt_depth_name = match->name;
    if (match->name != view.name)
      spdlog::debug("view {}: GT depth DEPTH_{} matched by camera pose", view.name, match->name);
  }
}

void check_size(const cv::Mat& image, const Camera& camera, const fs::path& path,
                const std::string& which) {
  require(image.cols == camera.width && image.rows == camera.height,
          "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " but the " +
              which + " camera is " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height),
          path.string(),
          "give camera files that match the images (--camera-dir or <root>/cam/*.yml)");
}

Camera camera_of(const CameraFile& f) { return f.camera; }

}  // namespace

bool looks_like_robi_scene(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kEnsenso / "list.txt", ec);
}

std::vector<std::string> read_robi_view_names(const fs::path& scene_dir) {
  return read_view_list(scene_dir / kEnsenso / "list.txt");
}

StereoRig read_rig_from_camera_dir(const fs::path& dir) {
  const CameraFile left = read_camera_yaml(dir / "Ensenso_LEFT.yml");
  CameraFile right = left;
  const fs::path right_file = dir / "Ensenso_RIGHT.yml";
  if (fs::exists(right_file)) {
    right = read_camera_yaml(right_file);
  } else {
    // Some versions of the public toolkit ship no Ensenso_RIGHT.yml. The rectified right camera
    // equals the left one except for its principal point; take the built-in Ensenso offset
    // cx_r - cx_l (SPEC §2.1), scaled to the image width.
    const StereoRig ensenso = StereoRig::ensenso_default();
    const double s = static_cast<double>(left.camera.width) / ensenso.left.width;
    right.camera.cx = left.camera.cx + ensenso.principal_offset() * s;
    spdlog::warn("{} is missing; right camera = left camera with the built-in Ensenso principal "
                 "point offset ({:.3f} px)",
                 right_file.string(), ensenso.principal_offset() * s);
  }
  StereoRig rig;
  rig.left = camera_of(left);
  rig.right = camera_of(right);
  rig.baseline_mm = left.baseline_mm;
  rig.depth_unit_mm = left.depth_unit_mm;
  rig.disparity_shift = left.disparity_shift;
  const fs::path depth_file = dir / "Ensenso_DEPTH.yml";
  if (!fs::exists(depth_file))
    spdlog::warn("{} is missing; the depth unit, baseline and disparity shift are taken from Ensenso_LEFT.yml",
                 depth_file.string());
  if (fs::exists(depth_file)) {
    // The depth image is registered to the left camera; its file carries the depth unit.
    const CameraFile depth = read_camera_yaml(depth_file);
    rig.depth_unit_mm = depth.depth_unit_mm;
    rig.baseline_mm = depth.baseline_mm;
    rig.disparity_shift = depth.disparity_shift;
    const Camera& d = depth.camera;
    if (d.width != rig.left.width || d.height != rig.left.height || d.fx != rig.left.fx ||
        d.fy != rig.left.fy || d.cx != rig.left.cx || d.cy != rig.left.cy)
      spdlog::warn("{}: depth camera intrinsics differ from Ensenso_LEFT.yml; binfuse uses the "
                   "left camera for depth",
                   depth_file.string());
  }
  // ROBI camera files do not record the image scale; the Ensenso sensor is 1280 pixels wide, so a
  // file without binfuse's `scaling` key is taken as scaled by width / 1280 (the robi-sample
  // fixture: 160 / 1280 = 1/8). Informational only: the intrinsics are used as written.
  for (Camera* c : {&rig.left, &rig.right})
    if (c->scaling == 1.0 && c->width != StereoRig::ensenso_default().left.width)
      c->scaling = static_cast<double>(c->width) / StereoRig::ensenso_default().left.width;
  if (left.baseline_mm != right.baseline_mm)
    spdlog::warn("{}: left and right camera files give different baselines ({} vs {} mm)",
                 dir.string(), left.baseline_mm, right.baseline_mm);
  rig.validate(dir.string());
  return rig;
}

// ---------------------------------------------------------------- reading

fs::path RobiScene::depth_path(size_t view) const {
  return scene_dir / kEnsenso / "Depth" / ("DEPTH_" + views.at(view).name + ".png");
}
fs::path RobiScene::gt_depth_path(size_t view) const {
  const RobiView& v = views.at(view);
  return (gt_depth_dir.empty() ? scene_dir / "GT_Depth_Raw" : gt_depth_dir) /
         ("DEPTH_" + (v.gt_depth_name.empty() ? v.name : v.gt_depth_name) + ".png");
}
fs::path RobiScene::pattern_path(size_t view, bool right) const {
  return scene_dir / kEnsenso / "StereoPattern" /
         ((right ? "RIGHT_" : "LEFT_") + views.at(view).name + ".bmp");
}
fs::path RobiScene::stereo_path(size_t view, bool right) const {
  return scene_dir / kEnsenso / "Stereo" /
         ((right ? "RIGHT_" : "LEFT_") + views.at(view).name + ".bmp");
}

namespace {
void require_view(const RobiScene& scene, size_t view) {
  require(view < scene.views.size(),
          "view index " + std::to_string(view) + " is out of range (" +
              std::to_string(scene.views.size()) + " views)",
          scene.scene_dir.string(), "use an index below the number of views");
}

DepthImage load_checked_depth(const RobiScene& scene, const fs::path& path) {
  DepthImage depth = read_depth_png(path, scene.rig.depth_unit_mm);
  check_size(depth, scene.rig.left, path, "left");
  if (cv::countNonZero(depth) == 0) spdlog::warn("{}: no valid depth (empty view)", path.string());
  return depth;
}
}  // namespace

DepthImage RobiScene::load_depth(size_t view) const {
  require_view(*this, view);
  return load_checked_depth(*this, depth_path(view));
}

DepthImage RobiScene::load_gt_depth(size_t view) const {
  require_view(*this, view);
  require(views[view].has_gt_depth, "view " + views[view].name + " has no GT_Depth_Raw depth",
          gt_depth_path(view).string(), "this scene has no sprayed ground-truth depth for the view");
  return load_checked_depth(*this, gt_depth_path(view));
}

std::pair<GrayImage, GrayImage> RobiScene::load_pattern_pair(size_t view) const {
  require_view(*this, view);
  require(views[view].has_pattern, "view " + views[view].name + " has no StereoPattern images",
          pattern_path(view, false).string(), "the scene lacks StereoPattern/{LEFT,RIGHT}_<view>.bmp");
  GrayImage l = read_gray_image(pattern_path(view, false));
  GrayImage r = read_gray_image(pattern_path(view, true));
  check_size(l, rig.left, pattern_path(view, false), "left");
  check_size(r, rig.right, pattern_path(view, true), "right");
  return {l, r};
}

std::pair<GrayImage, GrayImage> RobiScene::load_stereo_pair(size_t view) const {
  require_view(*this, view);
  require(views[view].has_stereo, "view " + views[view].name + " has no Stereo images",
          stereo_path(view, false).string(), "the scene lacks Stereo/{LEFT,RIGHT}_<view>.bmp");
  GrayImage l = read_gray_image(stereo_path(view, false));
  GrayImage r = read_gray_image(stereo_path(view, true));
  check_size(l, rig.left, stereo_path(view, false), "left");
  check_size(r, rig.right, stereo_path(view, true), "right");
  return {l, r};
}

fs::path RobiScene::object_model_path() const {
  return dataset_root / "Object_models" / (object_name + ".stl");
}

RobiScene read_robi_scene(const fs::path& scene_dir_in, const RobiReadOptions& options) {
  // A file where a scene folder is expected (a frame manifest, most often) is named as a file (F12).
  if (std::error_code ec; fs::exists(scene_dir_in, ec) && !fs::is_directory(scene_dir_in, ec)) {
    const bool json = scene_dir_in.extension() == ".json";
    throw Error(json ? "is a file (a frame manifest?), not a ROBI scene folder" : "is a file, not a ROBI scene folder",
                scene_dir_in.string(),
                json ? "this command needs a ROBI scene folder <root>/<Object>/Scene_<n>; a frame manifest is read by "
                       "binfuse info and binfuse fuse (TSDF methods)"
                     : "give a ROBI scene folder <root>/<Object>/Scene_<n>");
  }
  require(fs::is_directory(scene_dir_in), "scene folder does not exist", scene_dir_in.string(),
          "give a ROBI scene folder <root>/<Object>/Scene_<n>");
  RobiScene scene;
  scene.scene_dir = fs::weakly_canonical(fs::absolute(scene_dir_in));
  require(looks_like_robi_scene(scene.scene_dir), "not a ROBI scene folder (no Ensenso/list.txt)",
          scene.scene_dir.string(),
          fs::exists(scene.scene_dir / "list.txt")
              ? "give the scene folder (the parent of Ensenso/), not the Ensenso folder"
              : "give a folder <root>/<Object>/Scene_<n> holding Ensenso/list.txt");
  scene.object_name = scene.scene_dir.parent_path().filename().string();
  scene.dataset_root = scene.scene_dir.parent_path().parent_path();

  // Camera files: <root>/cam/, then options.camera_dir, then the built-in values (SPEC §2.1).
  const fs::path root_cam = scene.dataset_root / "cam";
  // Camera files there but not the left one (F12): name it, rather than fall back to the built-in
  // rig as though there were none and ignore the files that are there.
  if (!fs::exists(root_cam / "Ensenso_LEFT.yml")) {
    std::string present;
    for (const char* f : {"Ensenso_RIGHT.yml", "Ensenso_DEPTH.yml"})
      if (fs::exists(root_cam / f)) present += (present.empty() ? "" : " and ") + std::string(f);
    require(present.empty(), "Ensenso_LEFT.yml is missing, though " + present + " " +
                                 (present.find(" and ") == std::string::npos ? "is" : "are") + " there",
            (root_cam / "Ensenso_LEFT.yml").string(),
            "restore Ensenso_LEFT.yml (the left camera, which the depth is registered to; binfuse simulate writes "
            "all three), or remove the camera files to use the built-in Ensenso rig");
  }
  if (fs::exists(root_cam / "Ensenso_LEFT.yml")) {
    scene.rig = read_rig_from_camera_dir(root_cam);
    scene.rig_source = (root_cam / "Ensenso_{LEFT,RIGHT,DEPTH}.yml").string();
    if (options.camera_dir)
      spdlog::warn("camera files in {} take precedence over --camera-dir {} (SPEC §2.1 order)",
                   root_cam.string(), options.camera_dir->string());
  } else if (options.camera_dir) {
    require(fs::is_directory(*options.camera_dir), "camera folder does not exist",
            options.camera_dir->string(), "give the folder holding Ensenso_{LEFT,RIGHT,DEPTH}.yml");
    scene.rig = read_rig_from_camera_dir(*options.camera_dir);
    scene.rig_source = (*options.camera_dir / "Ensenso_{LEFT,RIGHT,DEPTH}.yml").string();
  } else {
    scene.rig = StereoRig::ensenso_default();
    scene.rig_source = "built-in Ensenso defaults";
  }

  const fs::path ensenso = scene.scene_dir / kEnsenso;
  const std::vector<std::string> names = read_view_list(ensenso / "list.txt");
  for (const std::string& name : names) {
    RobiView view;
    view.name = name;
    const fs::path depth_png = ensenso / "Depth" / ("DEPTH_" + name + ".png");
    const fs::path depth_json = ensenso / "Depth" / ("DEPTH_" + name + ".json");
    require(fs::exists(depth_png), "depth image of view '" + name + "' is missing",
            depth_png.string(), "every view in list.txt needs Depth/DEPTH_<view>.png and .json");
    view.T_world_camera = read_cam_pose(depth_json);

    const auto pair_exists = [&](const char* folder) {
      return fs::exists(ensenso / folder / ("LEFT_" + name + ".bmp")) &&
             fs::exists(ensenso / folder / ("RIGHT_" + name + ".bmp"));
    };
    view.has_pattern = pair_exists("StereoPattern");
    view.has_stereo = pair_exists("Stereo");

    for (const char* folder : {"StereoPattern", "Stereo"}) {
      const fs::path left_json = ensenso / folder / ("LEFT_" + name + ".json");
      if (fs::exists(left_json) && !same_pose(read_cam_pose(left_json), view.T_world_camera))
        spdlog::warn("{}: left camera pose differs from the depth image's cam_pose",
                     left_json.string());
      const fs::path right_json = ensenso / folder / ("RIGHT_" + name + ".json");
      if (!view.T_world_right && fs::exists(right_json)) view.T_world_right = read_cam_pose(right_json);
    }
    scene.views.push_back(std::move(view));
  }
  match_gt_depth(scene);

  const fs::path objects_json = scene.scene_dir / "GT_world2obj.json";
  if (fs::exists(objects_json)) {
    const nlohmann::json j = read_json_file(objects_json);
    require(j.is_object(), "GT_world2obj.json is not a JSON object", objects_json.string(),
            "write {\"Object_1\": [16 numbers], ...}");
    for (const auto& [key, value] : j.items())
      scene.objects[key] = pose_from_json(value, objects_json.string() + " (" + key + ")");
  } else {
    spdlog::debug("{}: no GT_world2obj.json; scene has no object poses", scene.scene_dir.string());
  }

  // Built-in values are native 1280x1024; a scene stored at a reduced scale (for example the
  // simulator's 0.5) without camera files is read with the rig scaled to its image size.
  if (scene.rig_source == "built-in Ensenso defaults") {
    const DepthImage first = read_depth_png(ensenso / "Depth" / ("DEPTH_" + names[0] + ".png"),
                                            scene.rig.depth_unit_mm);
    const double s = static_cast<double>(first.cols) / scene.rig.left.width;
    if (first.cols != scene.rig.left.width &&
        std::lround(scene.rig.left.height * s) == first.rows) {
      spdlog::warn("{}: no camera files; using the built-in Ensenso rig scaled by {} to {}x{}",
                   scene.scene_dir.string(), s, first.cols, first.rows);
      scene.rig = scene.rig.scaled(s);
      scene.rig_source = "built-in Ensenso defaults scaled by " + std::to_string(s);
    }
  }
  spdlog::debug("ROBI scene {}: {} views, rig from {}", scene.scene_dir.string(), scene.views.size(),
                scene.rig_source);
  return scene;
}

// ---------------------------------------------------------------- writing

namespace {

// What killed writers of <parent>/<scene> left: staging folders are removed; a scene set aside by
// finish() but not replaced (killed between its renames) is put back, or removed when the scene
// folder is there again.
void recover_killed_writers(const fs::path& parent, const std::string& scene) {
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  std::vector<fs::path> staging, old;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (dead_writer_pid(name, "." + scene + ".partial-") > 0) staging.push_back(e.path());
    if (dead_writer_pid(name, "." + scene + ".old-") > 0) old.push_back(e.path());
  }
  for (const auto& p : staging) fs::remove_all(p, ec);
  for (const auto& p : old) {
    if (!fs::exists(parent / scene)) {
      fs::rename(p, parent / scene, ec);
      spdlog::warn("put back {} (a killed run had set it aside to replace it)", (parent / scene).string());
    } else {
      fs::remove_all(p, ec);
    }
  }
}

}  // namespace

RobiWriter::RobiWriter(fs::path dataset_root, std::string object_name, int scene_number,
                       bool overwrite)
    : root_(std::move(dataset_root)), object_name_(std::move(object_name)) {
  require(!object_name_.empty() && object_name_.find_first_of("/\\") == std::string::npos,
          "object name must be a plain folder name", object_name_, "for example Zigzag");
  require(scene_number >= 0, "scene number must not be negative", std::to_string(scene_number),
          "use 1, 2, ...");
  const std::string scene = "Scene_" + std::to_string(scene_number);
  final_dir_ = root_ / object_name_ / scene;
  recover_killed_writers(root_ / object_name_, scene);
  std::error_code ec;
  if (fs::exists(final_dir_)) {
    const bool empty = fs::is_directory(final_dir_) && fs::is_empty(final_dir_);
    if (!empty) {
      require(overwrite, "scene folder already exists", final_dir_.string(),
              "pass overwrite (--overwrite) or choose another scene number");
      require(looks_like_robi_scene(final_dir_) || fs::exists(final_dir_ / kEnsenso),
              "refusing to overwrite a folder that is not a ROBI scene", final_dir_.string(),
              "remove it yourself or choose another scene number");
    }
  }
  scene_dir_ = root_ / object_name_ / ("." + scene + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(scene_dir_, ec);  // this process's own leftover (a writer of the same scene before)
  for (const char* sub : {"Depth", "StereoPattern", "Stereo"}) {
    fs::create_directories(scene_dir_ / kEnsenso / sub, ec);
    require(!ec, "cannot create folder: " + ec.message(), (scene_dir_ / kEnsenso / sub).string(),
            "check the path and its permissions");
  }
}

RobiWriter::~RobiWriter() {
  if (finished_) return;
  std::error_code ec;
  fs::remove_all(scene_dir_, ec);
}

fs::path RobiWriter::scene_dir() const { return scene_dir_; }

void RobiWriter::write_cameras(const StereoRig& rig) {
  rig.validate("RobiWriter::write_cameras");
  const auto file = [&](const Camera& c) {
    return CameraFile{c, rig.baseline_mm, rig.depth_unit_mm, rig.disparity_shift};
  };
  write_camera_yaml(root_ / "cam" / "Ensenso_LEFT.yml", file(rig.left));
  write_camera_yaml(root_ / "cam" / "Ensenso_RIGHT.yml", file(rig.right));
  write_camera_yaml(root_ / "cam" / "Ensenso_DEPTH.yml", file(rig.left));
  rig_ = rig;
}

void RobiWriter::write_view(const std::string& name, const Pose& T_world_left,
                            const Pose& T_world_right, const DepthImage& depth_mm,
                            const GrayImage& pattern_l, const GrayImage& pattern_r,
                            const GrayImage& stereo_l, const GrayImage& stereo_r) {
  require(!name.empty() && name.find_first_of("/\\ \t\r\n") == std::string::npos,
          "view name must be a plain word", name, "for example view_0");
  require(std::find(views_.begin(), views_.end(), name) == views_.end(),
          "view '" + name + "' was already written", scene_dir_.string(), "give unique view names");
  const fs::path ensenso = scene_dir_ / kEnsenso;
  require(!depth_mm.empty(), "depth image of view '" + name + "' is empty", ensenso.string(),
          "every ROBI view needs a depth image");
  if (rig_) {
    check_size(depth_mm, rig_->left, ensenso / "Depth" / ("DEPTH_" + name + ".png"), "left");
    if (!pattern_l.empty()) check_size(pattern_l, rig_->left, ensenso / "StereoPattern" / ("LEFT_" + name + ".bmp"), "left");
    if (!pattern_r.empty()) check_size(pattern_r, rig_->right, ensenso / "StereoPattern" / ("RIGHT_" + name + ".bmp"), "right");
    if (!stereo_l.empty()) check_size(stereo_l, rig_->left, ensenso / "Stereo" / ("LEFT_" + name + ".bmp"), "left");
    if (!stereo_r.empty()) check_size(stereo_r, rig_->right, ensenso / "Stereo" / ("RIGHT_" + name + ".bmp"), "right");
  }
  const double unit = rig_ ? rig_->depth_unit_mm : StereoRig{}.depth_unit_mm;
  write_depth_png(ensenso / "Depth" / ("DEPTH_" + name + ".png"), depth_mm, unit);
  write_cam_pose(ensenso / "Depth" / ("DEPTH_" + name + ".json"), T_world_left);
  const auto write_pair = [&](const char* folder, const GrayImage& l, const GrayImage& r) {
    if (!l.empty()) {
      write_gray_image(ensenso / folder / ("LEFT_" + name + ".bmp"), l);
      write_cam_pose(ensenso / folder / ("LEFT_" + name + ".json"), T_world_left);
    }
    if (!r.empty()) {
      write_gray_image(ensenso / folder / ("RIGHT_" + name + ".bmp"), r);
      write_cam_pose(ensenso / folder / ("RIGHT_" + name + ".json"), T_world_right);
    }
  };
  write_pair("StereoPattern", pattern_l, pattern_r);
  write_pair("Stereo", stereo_l, stereo_r);
  views_.push_back(name);
}

void RobiWriter::write_gt_depth(const std::string& name, const Pose& T_world_left,
                                const DepthImage& depth_mm) {
  require(!name.empty() && name.find_first_of("/\\ \t\r\n") == std::string::npos,
          "view name must be a plain word", name, "for example view_0");
  const fs::path dir = scene_dir_ / "GT_Depth_Raw";
  if (rig_) check_size(depth_mm, rig_->left, dir / ("DEPTH_" + name + ".png"), "left");
  const double unit = rig_ ? rig_->depth_unit_mm : StereoRig{}.depth_unit_mm;
  write_depth_png(dir / ("DEPTH_" + name + ".png"), depth_mm, unit);
  write_cam_pose(dir / ("DEPTH_" + name + ".json"), T_world_left);
}

void RobiWriter::write_objects(const std::map<std::string, Pose>& objects) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, pose] : objects) j[key] = pose_to_json(pose);
  write_json_file(scene_dir_ / "GT_world2obj.json", j);
}

void RobiWriter::finish() {
  require(!views_.empty(), "no view was written", scene_dir_.string(),
          "call write_view at least once before finish");
  std::string text;
  for (const std::string& v : views_) text += v + "\n";
  write_bytes_atomically(scene_dir_ / kEnsenso / "list.txt", text);
  // Publish: the old scene aside, the new one in, the old one removed. A kill between the renames
  // leaves the old scene under .Scene_<n>.old-<pid>, which the next writer puts back.
  std::error_code ec;
  const fs::path aside = final_dir_.parent_path() /
                         ("." + final_dir_.filename().string() + ".old-" + std::to_string(::getpid()));
  if (fs::exists(final_dir_)) {
    fs::remove_all(aside, ec);
    fs::rename(final_dir_, aside, ec);
    require(!ec, "cannot move the old scene aside: " + ec.message(), final_dir_.string(),
            "check the folder's permissions; the new scene is in " + scene_dir_.string());
  }
  fs::rename(scene_dir_, final_dir_, ec);
  if (ec) {
    std::error_code undo;
    if (fs::exists(aside)) fs::rename(aside, final_dir_, undo);
    throw Error("cannot move the new scene into place: " + ec.message(), final_dir_.string(),
                "check the folder's permissions and free space");
  }
  fs::remove_all(aside, ec);
  scene_dir_ = final_dir_;
  finished_ = true;
}

std::string object_name(int label) { return "Object_" + std::to_string(label); }

int object_label(const std::string& name) {
  const auto pos = name.find_last_of('_');
  try {
    return pos == std::string::npos ? -1 : std::stoi(name.substr(pos + 1));
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace binfuse::io
