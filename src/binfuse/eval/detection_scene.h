// The scene `binfuse detect` searches (SPEC §10.1) and the truth it is labelled against (SPEC
// §10.2): a PLY cloud or mesh as it is, or one view of a ROBI scene folder (the top-centre view,
// or one chosen by name or index) back-projected into the world frame.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>

#include "binfuse/core/point_cloud.h"
#include "binfuse/core/pose.h"
#include "binfuse/eval/detection_inputs.h"
#include "binfuse/io/robi.h"

namespace binfuse::eval {

struct DetectionScene {
  PointCloud cloud;                          // mm, scene frame (the world for a ROBI view)
  Pose T_world_camera = Pose::Identity();    // the view's camera pose; identity for a PLY
  std::string input;                         // "<view> raw depth", "<view> GT depth" or the PLY's file name
  std::optional<io::RobiScene> robi;         // the scene folder, when the scene is one
  std::optional<size_t> view;                // the ROBI view the cloud came from
  std::optional<Eigen::Vector3d> viewpoint;  // that view's camera centre (estimated normals point to it)
};

// path: a PLY cloud or mesh, or a ROBI scene folder. view (ROBI): a view name from
// Ensenso/list.txt or an index into it; empty: the top-centre view. gt_depth (ROBI): the view's
// GT_Depth_Raw instead of its raw depth. Throws binfuse::Error naming the path for a folder that
// is not a ROBI scene or a scene without points, and "view" for a view the scene lacks.
DetectionScene load_detection_scene(const std::filesystem::path& path, const std::string& view = {},
                                    bool gt_depth = false);

// The truth of the scene's hypotheses: truth_dir's (a ROBI scene folder; visibility from the
// scene's view when it is the scene's own folder, else from its top-centre view) when given, else
// the scene folder's own when it has GT_world2obj.json, else none. Throws binfuse::Error naming
// truth_dir when it is not a ROBI scene folder or has no GT_world2obj.json.
std::optional<DetectionTruth> detection_truth(const DetectionScene& scene, const std::filesystem::path& truth_dir = {});

}  // namespace binfuse::eval
