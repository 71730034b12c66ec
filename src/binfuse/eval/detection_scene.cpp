#include "binfuse/eval/detection_scene.h"

#include "binfuse/core/error.h"
#include "binfuse/eval/detection.h"

namespace binfuse::eval {

DetectionScene load_detection_scene(const std::filesystem::path& path, const std::string& view, bool gt_depth) {
  DetectionScene s;
  if (std::filesystem::is_directory(path)) {
    require(io::looks_like_robi_scene(path), "not a ROBI scene folder (no Ensenso/list.txt)", path.string(),
            "pass a PLY cloud / mesh or a ROBI scene folder");
    io::RobiScene robi = io::read_robi_scene(path);
    size_t v = 0;
    if (view.empty()) {
      v = top_centre_view_index(robi);
    } else {
      bool found = false;
      // A name or an index; the last view that matches wins, as a name may look like an index.
      for (size_t i = 0; i < robi.views.size(); ++i)
        if (robi.views[i].name == view || std::to_string(i) == view) v = i, found = true;
      require(found, "no view '" + view + "' in the scene", "view", "use a name from Ensenso/list.txt or an index");
    }
    s.cloud = cloud_from_view(robi, v, gt_depth);
    s.T_world_camera = robi.views[v].T_world_camera;
    s.input = robi.views[v].name + (gt_depth ? " GT depth" : " raw depth");
    s.viewpoint = s.T_world_camera.translation();
    s.view = v;
    s.robi = std::move(robi);
  } else {
    s.cloud = cloud_from_ply(path);
    s.input = path.filename().string();
  }
  require(!s.cloud.empty(), "the scene has no points", path.string(), "pass a cloud with vertices or a view with depth");
  return s;
}

std::optional<DetectionTruth> detection_truth(const DetectionScene& scene, const std::filesystem::path& truth_dir) {
  if (!truth_dir.empty()) {
    require(io::looks_like_robi_scene(truth_dir), "not a ROBI scene folder (no Ensenso/list.txt)", truth_dir.string(),
            "pass the ROBI scene folder whose GT_world2obj.json holds the true poses");
    const bool same = scene.robi && std::filesystem::equivalent(truth_dir, scene.robi->scene_dir);
    return read_detection_truth(io::read_robi_scene(truth_dir), same ? scene.view : std::nullopt);
  }
  if (scene.robi && std::filesystem::exists(scene.robi->scene_dir / "GT_world2obj.json"))
    return read_detection_truth(*scene.robi, scene.view);
  return std::nullopt;
}

}  // namespace binfuse::eval
