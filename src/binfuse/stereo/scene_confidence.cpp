#include "binfuse/stereo/scene_confidence.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/material_map.h"

namespace binfuse::stereo {
namespace {

// Maps of the views with ground truth stacked vertically, so that one evaluation pools them.
struct Pooled {
  std::vector<cv::Mat> confidence, mlm, ncc, left_right, shifts, truth, material;
  std::vector<std::string> material_names;

  void add(const ConfidenceMaps& maps, const FloatImage& shifts_px, const FloatImage& truth_px,
           const io::MaterialMap& materials) {
    if (!materials.ids.empty()) {
      material_names = materials.names;
      material.push_back(materials.ids);
    }
    confidence.push_back(maps.confidence);
    mlm.push_back(maps.mlm);
    ncc.push_back(maps.ncc);
    left_right.push_back(maps.left_right);
    shifts.push_back(shifts_px);
    truth.push_back(truth_px);
  }

  void evaluate(const SparsificationConfig& config, SceneConfidence& out) const {
    ConfidenceMaps maps;
    cv::vconcat(confidence, maps.confidence);
    cv::vconcat(mlm, maps.mlm);
    cv::vconcat(ncc, maps.ncc);
    cv::vconcat(left_right, maps.left_right);
    cv::Mat all_shifts, all_truth;
    cv::vconcat(shifts, all_shifts);
    cv::vconcat(truth, all_truth);
    out.pooled = evaluate_confidence_maps(maps, all_shifts, all_truth, config);
    if (material.size() != confidence.size()) return;  // not every view says which pixel is which
    cv::Mat ids;
    cv::vconcat(material, ids);
    for (size_t m = 0; m < material_names.size(); ++m) {
      const cv::Mat mask_expr = ids == static_cast<int>(m + 1);
      const cv::Mat_<uint8_t> mask(mask_expr);
      if (cv::countNonZero(mask) == 0) continue;
      try {
        out.materials.push_back({material_names[m], evaluate_confidence_maps(maps, all_shifts, all_truth, config, mask)});
      } catch (const Error&) {
        // No pixel of this material with depth and ground truth: nothing to report.
      }
    }
  }
};

}  // namespace

SceneConfidence scene_confidence(const io::RobiScene& scene, const SceneConfidenceConfig& config,
                                 const ViewConfidenceCallback& on_view) {
  SceneConfidence out;
  out.scene = scene.scene_dir.string();
  out.scene_views = scene.views.size();
  Pooled pooled;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    const auto& view = scene.views[v];
    if (!view.has_pattern) {
      spdlog::warn("view {} has no StereoPattern pair: skipped", view.name);
      continue;
    }
    const auto [left, right] = scene.load_pattern_pair(v);
    const FloatImage shifts = shifts_from_depth(scene.load_depth(v), scene.rig);
    ViewConfidence result{v, view.name, shift_range_of(shifts, config.confidence.shift_margin_px), 0, std::nullopt};
    if (result.range.empty()) {
      spdlog::warn("view {} has no valid depth: skipped", view.name);
      continue;
    }
    const DepthImage truth_depth = load_truth_depth(scene, v, config.truth);
    ConfidenceConfig c = config.confidence;
    c.left_right_baseline = !truth_depth.empty();
    const auto maps = compute_confidence(left, right, shifts, result.range, c);
    result.pixels = maps.pixels_with_shift;
    FloatImage truth;
    if (!truth_depth.empty()) {
      truth = shifts_from_depth(truth_depth, scene.rig);
      result.evaluation = evaluate_confidence_maps(maps, shifts, truth, config.sparsification);
    }
    if (on_view) on_view(result, maps);
    if (!truth.empty()) pooled.add(maps, shifts, truth, io::load_material_map(scene, v));
    out.views.push_back(std::move(result));
  }
  if (!pooled.confidence.empty()) pooled.evaluate(config.sparsification, out);
  require(!out.views.empty(), "none of the scene's " + std::to_string(scene.views.size()) +
                                  " views has a stereo pattern pair with valid depth: no confidence was computed",
          out.scene, "give a scene with Ensenso/StereoPattern images (binfuse simulate writes them; binfuse "
                     "analytic-scene does not)");
  return out;
}

std::string summary(const ConfidenceEvaluation& e) {
  std::string s = fmt::format("{} pixels, error rate (random AUC) {:.4f}, optimal AUC {:.4f}", e.pixels,
                              e.error_rate, e.optimal_auc);
  for (const auto& m : e.measures) s += fmt::format(", {} AUC {:.4f}", m.name, m.sparsification.curve.auc);
  return s;
}

std::string to_json(const SceneConfidence& result, const SceneConfidenceConfig& config) {
  nlohmann::json report;
  report["scene"] = result.scene;
  report["window_size_px"] = config.confidence.window_size_px;
  report["mlm_sigma"] = config.confidence.mlm_sigma;
  report["shift_margin_px"] = config.confidence.shift_margin_px;
  report["truth"] = to_string(config.truth);
  for (const auto& v : result.views) {
    nlohmann::json jv = {{"view", v.name}, {"min_shift", v.range.min_shift}, {"max_shift", v.range.max_shift},
                         {"pixels", v.pixels}};
    if (v.evaluation) jv["evaluation"] = nlohmann::json::parse(v.evaluation->to_json());
    report["views"].push_back(jv);
  }
  if (result.pooled) report["pooled"]["all"] = nlohmann::json::parse(result.pooled->to_json());
  for (const auto& m : result.materials)
    report["pooled"]["materials"][m.material] = nlohmann::json::parse(m.evaluation.to_json());
  return report.dump(2) + "\n";
}

}  // namespace binfuse::stereo
