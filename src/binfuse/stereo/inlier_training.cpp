#include "binfuse/stereo/inlier_training.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>


#include "binfuse/core/error.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/stereo/sgbm_matcher.h"
#include "binfuse/stereo/sparsification.h"

namespace binfuse::stereo {

TruthDepth truth_depth_from_string(const std::string& name, const std::string& where) {
  if (name == "auto") return TruthDepth::automatic;
  if (name == "exact") return TruthDepth::exact;
  if (name == "sprayed") return TruthDepth::sprayed;
  throw Error("unknown truth '" + name + "'", where, "use auto, exact (Sim/Exact_Depth) or sprayed (GT_Depth_Raw)");
}

std::string to_string(TruthDepth truth) {
  switch (truth) {
    case TruthDepth::automatic: return "auto";
    case TruthDepth::exact: return "exact";
    case TruthDepth::sprayed: return "sprayed";
  }
  return "auto";
}

DepthImage load_truth_depth(const io::RobiScene& scene, size_t view, TruthDepth truth) {
  const auto exact = scene.scene_dir / "Sim" / "Exact_Depth" / ("DEPTH_" + scene.views[view].name + ".png");
  if (truth == TruthDepth::exact || (truth == TruthDepth::automatic && std::filesystem::exists(exact))) {
    require(std::filesystem::exists(exact), "the scene has no exact depth (not simulated)", exact.string(),
            "use the sprayed truth (GT_Depth_Raw) for real data");
    return io::read_depth_png(exact, scene.rig.depth_unit_mm);
  }
  if (!scene.views[view].has_gt_depth) return {};
  return scene.load_gt_depth(view);
}

bool looks_like_middlebury_pair(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "im2.png") && std::filesystem::exists(dir / "im6.png") &&
         std::filesystem::exists(dir / "disp2.png");
}

void InlierTrainingConfig::validate() const {
  require(!inputs.empty(), "no training input given", "InlierTrainingConfig::inputs",
          "give ROBI scene folders with ground truth or Middlebury pair folders");
  require(middlebury_max_shift >= 1 && middlebury_max_shift <= 1024,
          "the Middlebury shift range [0, " + std::to_string(middlebury_max_shift) + "] is unusable",
          "InlierTrainingConfig::middlebury_max_shift", "use 63 for the quarter-size 2003 pairs");
  stereo::validate(confidence);
}

namespace {

// The raw disparity PNG of a Middlebury pair (stored x 4), single channel.
cv::Mat read_middlebury_disparity(const std::filesystem::path& path) {
  const cv::Mat m = io::read_image_file(path, "disparity image");
  require(m.channels() == 1, "the disparity image has " + std::to_string(m.channels()) + " channels", path.string(),
          "pass a single-channel disparity map (not a colour-coded picture)");
  return m;
}

size_t add_robi_scene(const std::filesystem::path& dir, const InlierTrainingConfig& c, InlierHistogram& histogram) {
  io::RobiReadOptions options;
  options.camera_dir = c.camera_dir;
  const io::RobiScene scene = io::read_robi_scene(dir, options);
  size_t used = 0;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    if (!scene.views[v].has_pattern) continue;
    const DepthImage truth_depth = load_truth_depth(scene, v, c.truth);
    if (truth_depth.empty()) continue;
    const auto [left, right] = scene.load_pattern_pair(v);
    const FloatImage shifts = shifts_from_depth(scene.load_depth(v), scene.rig);
    const ShiftRange range = shift_range_of(shifts, c.confidence.shift_margin_px);
    if (range.empty()) continue;
    const auto maps = compute_confidence(left, right, shifts, range, c.confidence);
    const FloatImage truth = shifts_from_depth(truth_depth, scene.rig);
    histogram.add_view(maps.confidence, shift_error(shifts, truth));
    ++used;
  }
  return used;
}

void add_middlebury_pair(const std::filesystem::path& dir, const InlierTrainingConfig& c, InlierHistogram& histogram) {
  const GrayImage left = io::read_gray_image(dir / "im2.png"), right = io::read_gray_image(dir / "im6.png");
  const ShiftRange range{0, c.middlebury_max_shift};
  const FloatImage shifts = sgbm_shifts(left, right, range);
  const FloatImage truth = shifts_from_disparity(read_middlebury_disparity(dir / "disp2.png"), 0.25, 1);
  const auto maps = compute_confidence(left, right, shifts, range, c.confidence);
  histogram.add_view(maps.confidence, shift_error(shifts, truth));
}

std::string truth_description(TruthDepth truth) {
  return truth == TruthDepth::automatic ? "Sim/Exact_Depth when present, else GT_Depth_Raw" : to_string(truth);
}

}  // namespace

InlierTraining train_inlier_model(const InlierTrainingConfig& config) {
  config.validate();
  InlierHistogram histogram(config.model);
  InlierTraining result;
  std::string sources;
  for (const auto& dir : config.inputs) {
    size_t used = 0;
    if (io::looks_like_robi_scene(dir)) {
      used = add_robi_scene(dir, config, histogram);
    } else if (looks_like_middlebury_pair(dir)) {
      add_middlebury_pair(dir, config, histogram);
      used = 1;
    } else {
      throw Error("neither a ROBI scene (Ensenso/list.txt) nor a Middlebury folder (im2.png, im6.png, disp2.png)",
                  dir.string(), "pass scene folders .../<Object>/Scene_<n> or Middlebury pair folders");
    }
    if (used == 0) spdlog::warn("{}: no view with a pattern pair and ground-truth depth", dir.string());
    const std::filesystem::path absolute = std::filesystem::absolute(dir).lexically_normal();
    result.inputs.push_back({absolute, used});
    result.views += used;
    sources += (sources.empty() ? "" : ", ") + absolute.string() + fmt::format(" ({} views)", used);
  }
  require(result.views > 0, "no view with ground truth among the inputs", "InlierTrainingConfig::inputs",
          "pass scenes with GT_Depth_Raw (or Middlebury folders)");
  const std::string provenance =
      fmt::format("{}; raw shifts vs ground truth ({}); confidence: window {} px, MLM sigma {}, shift margin {} px",
                  sources, truth_description(config.truth), config.confidence.window_size_px,
                  config.confidence.mlm_sigma, config.confidence.shift_margin_px);
  result.model = InlierModel::train(histogram, provenance);
  result.labelled_pixels = histogram.total();
  return result;
}

}  // namespace binfuse::stereo
