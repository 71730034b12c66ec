// binfuse detect: 6D poses of a part in a scene with the PPF detector (SPEC §10.1). The scene is
// a PLY cloud or mesh (its vertices; normals used when present, else estimated) or a ROBI scene
// folder, whose top-centre view (or --view) raw depth is back-projected into the world frame.
// Writes the top-K hypotheses as JSON: 4x4 poses in the world and camera frames, score, votes;
// with ground truth (--truth, or the scene folder's own GT_world2obj.json) each hypothesis is
// labelled correct or not under SPEC §10.2 and the true poses are written beside them.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/detection_report.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/number_list.h"
#include "binfuse/pose/ppf_detector.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct DetectArgs {
  std::string model, scene, view, out, model_cache, crop, viewpoint, truth;
  int top = 10;
  int threads = 0;
  double model_scale = 1.0;
  bool no_icp = false, gt_depth = false;
  pose::PpfConfig config;
};

void run_detect(DetectArgs& a) {
  require(a.top >= 1, "--top must be at least 1 (got " + std::to_string(a.top) + ")", "--top",
          "ask for 1 or more hypotheses");
  // The output paths before the model or the scene is read (docs/reliability.md, F12, F14): a
  // folder, or a parent that is a file, is refused naming the flag instead of after the detection.
  io::check_output_file(a.out, "--out");
  // An existing cache file is read (and rewritten only when stale), so it may sit in a read-only
  // folder; a missing one, or a folder in its place, is checked as an output.
  if (!a.model_cache.empty() && !std::filesystem::is_regular_file(a.model_cache))
    io::check_output_file(a.model_cache, "--model-cache");
  // The ROBI-only flags with a PLY scene are not used: said on stderr, as fuse says of the PSDF's
  // flags with a TSDF method (docs/reliability.md, F11).
  if (std::filesystem::is_regular_file(a.scene)) {
    if (!a.view.empty())
      spdlog::warn("--view {} is ignored: the scene {} is a PLY cloud or mesh (--view picks a view of a ROBI scene folder)",
                   a.view, a.scene);
    if (a.gt_depth)
      spdlog::warn("--gt-depth is ignored: the scene {} is a PLY cloud or mesh (--gt-depth reads a ROBI view's "
                   "GT_Depth_Raw)",
                   a.scene);
  }
  // A --sampling-ratio finer than the ICP's default 0.01 takes the ICP's with it, so that every value
  // the flag's range names works (it was refused as PPF config.model.icp_sampling_ratio, which no
  // flag sets).
  a.config.model.set_sampling_ratio(a.config.model.sampling_ratio);
  ThreadLimit threads(a.threads);
  eval::DetectionRequest r;
  r.model = a.model;
  r.scene = a.scene;
  r.view = a.view;
  r.gt_depth = a.gt_depth;
  r.truth = a.truth;
  r.model_cache = a.model_cache;
  r.model_scale = a.model_scale;
  r.ppf = a.config;
  r.ppf.max_hypotheses = a.top;
  r.ppf.refine_icp = !a.no_icp;
  if (!a.crop.empty()) {
    const auto c = io::parse_numbers(a.crop, 6, "--crop", "give xmin,ymin,zmin,xmax,ymax,zmax in mm (scene frame)");
    r.ppf.crop_box = Eigen::AlignedBox3f(Eigen::Vector3d(c[0], c[1], c[2]).cast<float>(),
                                         Eigen::Vector3d(c[3], c[4], c[5]).cast<float>());
  }
  if (!a.viewpoint.empty()) {
    const auto v = io::parse_numbers(a.viewpoint, 3, "--viewpoint", "give x,y,z in mm (scene frame)");
    r.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  const eval::DetectionReport det = eval::run_detection(r);
  io::write_json_file(a.out, det.to_json(), 2);
  std::cout << fmt::format("{}: {} hypotheses from {} ({} scene points, {:.2f} s) -> {}\n", a.model, det.hypotheses.size(),
                           det.input, det.stats.scene_points, det.detect_seconds, a.out);
  for (size_t k = 0; k < std::min<size_t>(3, det.hypotheses.size()); ++k) {
    const auto t = det.hypotheses[k].T_scene_model.translation();
    std::cout << fmt::format("  #{} score {:.0f} at ({:.1f}, {:.1f}, {:.1f}) mm", k + 1, det.hypotheses[k].score, t.x(),
                             t.y(), t.z());
    if (det.truth)
      std::cout << fmt::format(", {} ({} {:.2f} mm)", det.labels[k].correct ? "correct" : "wrong",
                               eval::error_metric_name(det.truth->kind), det.labels[k].error_mm);
    std::cout << "\n";
  }
  if (det.truth)
    std::cout << fmt::format("  {} of {} hypotheses correct against {} ground-truth instances in {}\n", det.correct_count(),
                             det.hypotheses.size(), det.truth->instances.size(), det.truth->source.string());
}

const RegisterCommand reg("detect", [](CLI::App& app) {
  auto a = std::make_shared<DetectArgs>();
  CLI::App* sub = app.add_subcommand("detect", "6D poses of a part in a cloud, mesh or ROBI view (PPF, SPEC §10.1)");
  sub->add_option("--model", a->model, "part model: STL / OBJ / PLY (mm) or a trained .ppf file")->required();
  sub->add_option("--scene", a->scene, "scene: PLY cloud or mesh, or a ROBI scene folder")->required();
  sub->add_option("--out", a->out, "output JSON with the hypotheses")->required();
  sub->add_option("--view", a->view, "ROBI scene: view name or index (default: the top-centre view)");
  sub->add_flag("--gt-depth", a->gt_depth, "ROBI scene: use GT_Depth_Raw instead of the raw depth");
  sub->add_option("--truth", a->truth,
                  "ROBI scene folder with GT_world2obj.json (default: --scene when it is one): label each "
                  "hypothesis correct / error_mm / gt_instance (ADD or ADD-S < 0.1 d, greedy one-to-one in score "
                  "order, SPEC §10.2) and write truth_poses; a PLY scene must be in that scene's world frame");
  sub->add_option("--top", a->top, "number of hypotheses (K)")->capture_default_str();
  sub->add_option("--model-cache", a->model_cache, "trained model file, reused when it matches the model and settings");
  sub->add_option("--model-scale", a->model_scale, "multiply the model's coordinates (1000 for a model in metres)")
      ->capture_default_str();
  sub->add_option("--crop", a->crop, "crop box xmin,ymin,zmin,xmax,ymax,zmax (mm, scene frame)");
  sub->add_option("--viewpoint", a->viewpoint,
                  "PLY scene: x,y,z that estimated normals point to (default: origin); a ROBI view's is its camera "
                  "centre, and --viewpoint with a ROBI scene folder is an error");
  sub->add_flag("--no-icp", a->no_icp, "skip the ICP refinement");
  sub->add_option("--sampling-ratio", a->config.model.sampling_ratio, "tau_d / d")->capture_default_str();
  sub->add_option("--max-pair-table-mb", a->config.model.max_pair_table_mb,
                  "largest pair table training may build, MB (16 bytes per ordered pair of voting samples)")
      ->capture_default_str();
  sub->add_option("--reference-step", a->config.reference_point_step, "every N-th scene point is a reference point")
      ->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run_detect(*a); });
}, {{"PPF config.crop_box", "--crop"}, {"PPF config.viewpoint", "--viewpoint"},
      {"PPF config.reference_point_step", "--reference-step"}, {"PPF config.model.sampling_ratio", "--sampling-ratio"},
      {"PPF config.model.max_pair_table_mb", "--max-pair-table-mb"},
      {"scale_to_mm", "--model-scale"}});

}  // namespace
}  // namespace binfuse::cli
