#include "binfuse/eval/detection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/sim_scene_file.h"

namespace binfuse::eval {

void DetectionProtocolConfig::validate(const std::string& where) const {
  require(std::isfinite(visibility_threshold) && visibility_threshold >= 0.0 && visibility_threshold <= 1.0,
          "the visibility threshold must be in [0, 1]", where + ".visibility_threshold", "use 0.5 (or 0.1)");
  require(std::isfinite(correct_ratio) && correct_ratio > 0.0, "the correctness ratio must be positive",
          where + ".correct_ratio", "use 0.1 (x d)");
}

SceneMatch match_detections(std::span<const ScoredPose> hypotheses,
                            std::span<const GroundTruthInstance> instances,
                            const pose::PoseErrorMetric& metric, pose::PoseErrorKind kind,
                            double diameter_mm, const DetectionProtocolConfig& config) {
  config.validate("detection protocol");
  SceneMatch out;
  std::vector<size_t> counted;
  for (size_t i = 0; i < instances.size(); ++i)
    if (instances[i].visib_fract >= config.visibility_threshold) counted.push_back(i);
  out.counted = static_cast<int>(counted.size());
  std::vector<size_t> order(hypotheses.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return hypotheses[a].score > hypotheses[b].score; });
  if (order.size() > counted.size()) order.resize(counted.size());
  std::vector<bool> taken(instances.size(), false);
  const double limit = config.correct_ratio * diameter_mm;
  for (size_t h : order) {
    int best = -1;
    double best_error = std::numeric_limits<double>::infinity(), smallest = best_error;
    for (size_t i : counted) {
      const double e = metric.error(kind, hypotheses[h].T_world_object, instances[i].T_world_object);
      smallest = std::min(smallest, e);
      if (!taken[i] && e < limit && e < best_error) best = static_cast<int>(i), best_error = e;
    }
    out.matched_instance.push_back(best);
    out.best_error_mm.push_back(smallest);
    if (best >= 0) {
      taken[static_cast<size_t>(best)] = true;
      ++out.matched;
    }
  }
  return out;
}

double DetectionTally::rate_percent() const {
  return instances > 0 ? 100.0 * static_cast<double>(matched) / static_cast<double>(instances)
                       : std::numeric_limits<double>::quiet_NaN();
}

std::string top_centre_view(const std::filesystem::path& scene_dir) {
  const auto file = io::sim_scene_file(scene_dir);
  const nlohmann::json j = io::read_json_file(file);
  require(j.contains("top_centre_view") && j["top_centre_view"].is_string() &&
              !j["top_centre_view"].get<std::string>().empty(),
          "no top_centre_view entry", file.string(), io::kResimulateFix);
  return j["top_centre_view"].get<std::string>();
}

size_t top_centre_view_index(const io::RobiScene& scene) {
  require(!scene.views.empty(), "the scene has no views", scene.scene_dir.string(), "check Ensenso/list.txt");
  if (std::filesystem::exists(io::sim_scene_file(scene.scene_dir))) {
    const std::string name = top_centre_view(scene.scene_dir);
    for (size_t i = 0; i < scene.views.size(); ++i)
      if (scene.views[i].name == name) return i;
    throw Error("the top-centre view '" + name + "' is not in list.txt", io::sim_scene_file(scene.scene_dir).string(),
                io::kResimulateFix);
  }
  size_t best = 0;
  double best_down = -2.0;
  for (size_t i = 0; i < scene.views.size(); ++i) {
    const double down = -(scene.views[i].T_world_camera.linear().col(2).z());  // optical axis . (-z)
    if (down > best_down + 1e-9) best = i, best_down = down;
  }
  return best;
}

std::vector<GroundTruthInstance> read_ground_truth_instances(const io::RobiScene& scene,
                                                             const std::string& view) {
  const auto file = scene.scene_dir / "Sim" / "visibility.json";
  const nlohmann::json j = io::read_json_file(file);
  require(j.contains(view), "no visibility entry for view '" + view + "'", file.string(),
          io::kResimulateFix);
  require(!scene.objects.empty(), "the scene has no ground-truth objects",
          (scene.scene_dir / "GT_world2obj.json").string(), io::kResimulateFix);
  std::vector<GroundTruthInstance> out;
  for (const auto& [name, pose] : scene.objects) {
    require(j[view].contains(name) && j[view][name].contains("visib_fract"),
            "no visib_fract for " + name + " in view " + view, file.string(), io::kResimulateFix);
    const nlohmann::json& v = j[view][name]["visib_fract"];
    require(v.is_number(), "visib_fract of " + name + " in view " + view + " is not a number", file.string(),
            io::kResimulateFix);
    const double fraction = v.get<double>();
    require(std::isfinite(fraction) && fraction >= 0.0 && fraction <= 1.0,
            fmt::format("visib_fract of {} in view {} is {}, not a fraction in [0, 1]", name, view, fraction),
            file.string(), io::kResimulateFix);
    out.push_back({name, pose, fraction});
  }
  return out;
}

pose::PoseErrorKind error_kind_of(const io::RobiScene& scene) {
  const auto file = io::sim_scene_file(scene.scene_dir);
  if (!std::filesystem::exists(file)) return pose::PoseErrorKind::add;
  const nlohmann::json j = io::read_json_file(file);
  const auto symmetry = io::optional_string(j, {"part", "symmetry"}, file.string(), io::kResimulateFix);
  return symmetry && *symmetry != "none" ? pose::PoseErrorKind::add_s : pose::PoseErrorKind::add;
}

}  // namespace binfuse::eval
