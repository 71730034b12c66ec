// binfuse train-inlier-model: learns the confidence -> inlier probability mapping of SPEC §4 from
// data with ground truth (ROBI scenes or Middlebury-style folders): argument parsing, one call of
// stereo::train_inlier_model, the model file.
#include <fmt/format.h>

#include <iostream>

#include "binfuse/core/parallel.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/stereo/inlier_training.h"
#include "command.h"
#include "confidence_flags.h"

namespace binfuse::cli {
namespace {

struct TrainArgs {
  std::vector<std::string> inputs;
  std::string out, truth = "auto";
  int threads = 0;
  stereo::InlierTrainingConfig config;
};

void run_train(TrainArgs& a) {
  a.config.truth = stereo::truth_depth_from_string(a.truth, "--truth");
  a.config.inputs.assign(a.inputs.begin(), a.inputs.end());
  // Before the training (F12): a folder, or a path under a file, is named as such.
  io::check_output_file(a.out, "--out");
  ThreadLimit threads(a.threads);
  const stereo::InlierTraining t = stereo::train_inlier_model(a.config);
  t.model.save(a.out);
  std::cout << fmt::format("{} views, {} labelled pixels, inlier prior {:.4f} -> {}\n", t.views, t.labelled_pixels,
                           t.model.prior_inlier(), a.out);
}

const RegisterCommand reg("train-inlier-model", [](CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand("train-inlier-model",
                                     "learn confidence -> inlier probability (SPEC §4) from data with ground truth");
  sub->add_option("inputs", a->inputs, "ROBI scene folders (with GT_Depth_Raw) or Middlebury pair folders")
      ->required();
  sub->add_option("--out", a->out, "model JSON")->required();
  sub->add_option("--bins", a->config.model.bins, "histogram bins over [0, 1]")->capture_default_str();
  sub->add_option("--inlier-threshold-px", a->config.model.inlier_threshold_px, "inlier when |shift error| <= this")
      ->capture_default_str();
  sub->add_option("--camera-dir", a->config.camera_dir, "camera folder when <root>/cam has none");
  sub->add_option("--truth", a->truth, "ROBI scenes: auto, exact (Sim/Exact_Depth) or sprayed (GT_Depth_Raw)")
      ->capture_default_str();
  sub->add_option("--middlebury-max-shift", a->config.middlebury_max_shift,
                  "SGBM range [0, this] for Middlebury folders")
      ->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  add_confidence_flags(*sub, a->config.confidence);
  sub->callback([a] { run_train(*a); });
}, confidence_field_flags({{"InlierTrainingConfig::middlebury_max_shift", "--middlebury-max-shift"},
                           {"InlierTrainingConfig::inputs", "inputs"}}));

}  // namespace
}  // namespace binfuse::cli
