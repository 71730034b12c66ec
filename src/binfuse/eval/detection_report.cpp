#include "binfuse/eval/detection_report.h"

#include <chrono>
#include <filesystem>
#include <utility>

#include "binfuse/core/error.h"
#include "binfuse/eval/detection_scene.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"

namespace binfuse::eval {

size_t DetectionReport::correct_count() const {
  size_t n = 0;
  for (const auto& l : labels)
    if (l.correct) ++n;
  return n;
}

nlohmann::json DetectionReport::to_json() const {
  nlohmann::json out = {
      {"model", model}, {"scene", scene}, {"input", input}, {"diameter_mm", diameter_mm},
      {"model_samples", model_samples}, {"model_pairs", model_pairs},
      {"model_from_cache", model_from_cache}, {"train_seconds", train_seconds}, {"detect_seconds", detect_seconds},
      {"T_world_camera", io::pose_to_json(T_world_camera)},
      {"frames", "T_world_object: scene frame (the world for a ROBI view, the PLY's own frame otherwise); "
                 "T_camera_object = T_world_camera^-1 T_world_object"},
      {"stats", stats_json(stats)},
      {"hypotheses", hypotheses_json(hypotheses, T_world_camera)}};
  if (truth) write_truth_labels(out, labels, *truth, diameter_mm);
  return out;
}

DetectionReport run_detection(const DetectionRequest& r) {
  // A ROBI view's normals point to its camera centre (the view's pose): a viewpoint given with such a
  // scene used to be dropped without a word (docs/reliability.md, F10).
  require(!r.viewpoint || !std::filesystem::is_directory(r.scene) || !io::looks_like_robi_scene(r.scene),
          "a viewpoint cannot be given with a ROBI scene folder: the view's estimated normals point to its camera "
          "centre, taken from the view's pose",
          "viewpoint", "leave the viewpoint out for a ROBI scene folder, or give it with a PLY cloud of the view");
  pose::PpfConfig config = r.ppf;
  if (r.viewpoint) config.viewpoint = *r.viewpoint;
  // The detector's settings before the scene or the model is read (pose::detect checks them again,
  // under the same name, "PPF config").
  config.validate("PPF config");
  const DetectionScene scene = load_detection_scene(r.scene, r.view, r.gt_depth);
  if (scene.viewpoint) config.viewpoint = *scene.viewpoint;
  DetectionReport out;
  out.truth = detection_truth(scene, r.truth);
  const LoadedModel model = load_model(r.model, r.model_scale, config.model, r.model_cache, "PPF config.model");
  warn_on_unit_mismatch(model.ppf.diameter_mm, scene.cloud, r.model);
  const auto t0 = std::chrono::steady_clock::now();
  pose::PpfDetection det = pose::detect(model.ppf, scene.cloud, config, r.scene);
  out.detect_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.model = r.model;
  out.scene = r.scene;
  out.input = scene.input;
  out.diameter_mm = model.ppf.diameter_mm;
  out.model_samples = model.ppf.points.size();
  out.model_pairs = model.ppf.pair_count();
  out.model_from_cache = model.from_cache;
  out.train_seconds = model.train_seconds;
  out.T_world_camera = scene.T_world_camera;
  out.hypotheses = std::move(det.hypotheses);
  out.stats = det.stats;
  if (out.truth) {
    std::vector<ScoredPose> scored;
    for (const auto& h : out.hypotheses) scored.push_back({h.T_scene_model, h.score});
    out.labels = label_hypotheses(scored, *out.truth, pose::PoseErrorMetric(model.vertices), out.diameter_mm);
  }
  return out;
}

}  // namespace binfuse::eval
