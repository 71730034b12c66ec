// binfuse train-inlier-model: learns the confidence -> inlier probability mapping of SPEC §4 from
// data with ground truth: ROBI scenes (raw depth vs GT_Depth_Raw, real or simulated) or
// Middlebury-style folders (im2.png / im6.png / disp2.png: raw disparity from StereoSGBM, labels
// from the ground-truth disparity / 4).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/robi.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_model.h"
#include "binfuse/stereo/sgbm_matcher.h"
#include "binfuse/stereo/sparsification.h"
#include "command.h"
#include "confidence_io.h"

namespace binfuse::cli {
namespace {

struct TrainArgs {
  std::vector<std::string> inputs;
  std::string out, camera_dir, truth = "auto";
  int middlebury_max_shift = 63;
  int threads = 0;
  stereo::InlierModelConfig model;
  stereo::ConfidenceConfig config;
};

bool looks_like_middlebury(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "im2.png") && std::filesystem::exists(dir / "im6.png") &&
         std::filesystem::exists(dir / "disp2.png");
}

void run_train(const TrainArgs& a) {
  stereo::validate(a.config);
  check_truth_option(a.truth);
  ThreadLimit threads(a.threads);
  stereo::InlierHistogram histogram(a.model);
  size_t views = 0;
  std::string sources;
  for (const auto& input : a.inputs) {
    const std::filesystem::path dir(input);
    size_t used = 0;
    if (io::looks_like_robi_scene(dir)) {
      io::RobiReadOptions options;
      if (!a.camera_dir.empty()) options.camera_dir = a.camera_dir;
      const io::RobiScene scene = io::read_robi_scene(dir, options);
      for (size_t v = 0; v < scene.views.size(); ++v) {
        if (!scene.views[v].has_pattern) continue;
        const DepthImage truth_depth = load_truth_depth(scene, v, a.truth);
        if (truth_depth.empty()) continue;
        const auto [left, right] = scene.load_pattern_pair(v);
        const FloatImage shifts = stereo::shifts_from_depth(scene.load_depth(v), scene.rig);
        const stereo::ShiftRange range = stereo::shift_range_of(shifts, a.config.shift_margin_px);
        if (range.empty()) continue;
        const auto maps = stereo::compute_confidence(left, right, shifts, range, a.config);
        const FloatImage truth = stereo::shifts_from_depth(truth_depth, scene.rig);
        histogram.add_view(maps.confidence, stereo::shift_error(shifts, truth));
        ++used;
      }
    } else if (looks_like_middlebury(dir)) {
      const GrayImage left = io::read_gray_image(dir / "im2.png"), right = io::read_gray_image(dir / "im6.png");
      const stereo::ShiftRange range{0, a.middlebury_max_shift};
      const FloatImage shifts = stereo::sgbm_shifts(left, right, range);
      const FloatImage truth = stereo::shifts_from_disparity(read_disparity(dir / "disp2.png"), 0.25, 1);
      const auto maps = stereo::compute_confidence(left, right, shifts, range, a.config);
      histogram.add_view(maps.confidence, stereo::shift_error(shifts, truth));
      used = 1;
    } else {
      throw Error("neither a ROBI scene (Ensenso/list.txt) nor a Middlebury folder (im2.png, im6.png, disp2.png)",
                  input, "pass scene folders .../<Object>/Scene_<n> or Middlebury pair folders");
    }
    if (used == 0) spdlog::warn("{}: no view with a pattern pair and ground-truth depth", input);
    views += used;
    sources += (sources.empty() ? "" : ", ") + std::filesystem::absolute(dir).lexically_normal().string() +
               fmt::format(" ({} views)", used);
  }
  require(views > 0, "no view with ground truth among the inputs", "train-inlier-model",
          "pass scenes with GT_Depth_Raw (or Middlebury folders)");
  const std::string provenance = fmt::format(
      "{}; raw shifts vs ground truth ({}); confidence: window {} px, MLM sigma {}, shift margin {} px",
      sources, a.truth == "auto" ? "Sim/Exact_Depth when present, else GT_Depth_Raw" : a.truth, a.config.window_size_px, a.config.mlm_sigma, a.config.shift_margin_px);
  const auto model = stereo::InlierModel::train(histogram, provenance);
  model.save(a.out);
  std::cout << fmt::format("{} views, {} labelled pixels, inlier prior {:.4f} -> {}\n", views, histogram.total(),
                           model.prior_inlier(), a.out);
}

const RegisterCommand reg("train-inlier-model", [](CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand("train-inlier-model",
                                     "learn confidence -> inlier probability (SPEC §4) from data with ground truth");
  sub->add_option("inputs", a->inputs, "ROBI scene folders (with GT_Depth_Raw) or Middlebury pair folders")
      ->required();
  sub->add_option("--out", a->out, "model JSON")->required();
  sub->add_option("--bins", a->model.bins, "histogram bins over [0, 1]")->capture_default_str();
  sub->add_option("--inlier-threshold-px", a->model.inlier_threshold_px, "inlier when |shift error| <= this")
      ->capture_default_str();
  sub->add_option("--camera-dir", a->camera_dir, "camera folder when <root>/cam has none");
  sub->add_option("--truth", a->truth, "ROBI scenes: auto, exact (Sim/Exact_Depth) or sprayed (GT_Depth_Raw)")
      ->capture_default_str();
  sub->add_option("--middlebury-max-shift", a->middlebury_max_shift, "SGBM range [0, this] for Middlebury folders")
      ->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  add_confidence_flags(*sub, a->config);
  sub->callback([a] { run_train(*a); });
});

}  // namespace
}  // namespace binfuse::cli
