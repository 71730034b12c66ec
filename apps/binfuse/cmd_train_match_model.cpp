// binfuse train-match-model: learns the view planner's match model (docs/nbv.md) from simulated
// scenes against their exact truth: argument parsing, one call of eval::train_match_model, the file.
#include <fmt/format.h>

#include <iostream>

#include "binfuse/core/parallel.h"
#include "binfuse/eval/match_model_training.h"
#include "command.h"

namespace binfuse::cli {
namespace {

struct TrainMatchArgs {
  std::vector<std::filesystem::path> scenes;
  std::string out;
  int threads = 0;
  eval::MatchTrainingConfig config;
  nbv::MatchModelConfig model;
};

const RegisterCommand reg("train-match-model", [](CLI::App& app) {
  auto a = std::make_shared<TrainMatchArgs>();
  CLI::App* sub = app.add_subcommand("train-match-model",
                                     "learn the next-best-view match model from simulated scenes (the train split)");
  sub->add_option("scenes", a->scenes, "simulated ROBI scene folders")->required();
  sub->add_option("--out", a->out, "model JSON")->required();
  sub->add_option("--pixel-stride", a->config.pixel_stride, "every Nth pixel of every Nth row")->capture_default_str();
  sub->add_option("--view-stride", a->config.view_stride, "every Nth view")->capture_default_str();
  sub->add_option("--good-tolerance-mm", a->model.good_tolerance_mm, "good when the raw depth is within this of the exact")
      ->capture_default_str();
  sub->add_flag("!--all-pixels", a->config.objects_only, "learn from the bin's pixels too, not only the parts'");
  sub->add_option("--bin-deg", a->model.bin_deg, "angle bin")->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] {
    ThreadLimit threads(a->threads);
    const eval::MatchTraining t = eval::train_match_model(a->scenes, a->config, a->model);
    t.model.save(a->out);
    std::cout << fmt::format("{} views, {} points seen by all three eyes, {:.1f} % good -> {}\n", t.stats.views,
                             t.stats.visible, 100.0 * static_cast<double>(t.stats.good) / static_cast<double>(t.stats.visible),
                             a->out);
  });
}, {{"match model bin_deg", "--bin-deg"}, {"match model good_tolerance_mm", "--good-tolerance-mm"}});

}  // namespace
}  // namespace binfuse::cli
