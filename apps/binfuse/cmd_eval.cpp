// binfuse eval: reconstruction accuracy, outliers and completeness against the ground truth
// (SPEC §9) of a ROBI scene (simulated: exact meshes; real: TSDF of GT_Depth_Raw), for a given
// mesh (--mesh) or for fusions that it runs itself (--methods), with the convergence curve.
#include <fmt/format.h>
#include <filesystem>
#include <sstream>

#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"
#include "binfuse/io/view_selection.h"
#include "binfuse/report/recon_table.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {
namespace {

struct EvalArgs {
  std::vector<std::string> meshes;
  std::string scene, methods, json, mesh_dir, observation_cache, truth_visibility = "sensor";
  io::RobiReadOptions robi;
  size_t convergence_every = 0;
  FuseConfig config;
  eval::TruthConfig truth;
  eval::SurfaceMetricsConfig metrics;
};

// The --mesh values as files: a value that names an existing file is one mesh (its path may hold
// commas), any other value is a comma-separated list (a.ply,b.ply); --mesh may also be repeated.
std::vector<std::filesystem::path> mesh_files(const std::vector<std::string>& values) {
  std::vector<std::filesystem::path> out;
  for (const std::string& value : values) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(value, ec)) {
      out.emplace_back(value);
      continue;
    }
    std::stringstream items(value);
    for (std::string item; std::getline(items, item, ',');)
      if (!item.empty()) out.emplace_back(item);
  }
  return out;
}

void run_eval(EvalArgs& a) {
  require(a.meshes.empty() != a.methods.empty(), "give exactly one of --mesh and --methods", "binfuse eval",
          "--mesh m.ply (or a.ply,b.ply) evaluates meshes; --methods tsdf,psdf fuses and evaluates");
  a.config.validate();
  // Output paths before any work (F14): a bad --json or --mesh-dir fails now, not after the evaluation.
  if (!a.json.empty()) io::check_output_file(a.json, "--json");
  if (!a.mesh_dir.empty()) io::check_output_folder(a.mesh_dir, "--mesh-dir");
  a.truth.visibility = eval::truth_visibility_from_string(a.truth_visibility, "--truth-visibility");
  // The truth and metric settings before the scene is read: --inlier-distance-mm 0 on a scene without
  // ground truth was reported as the missing ground truth.
  a.truth.validate();
  a.metrics.validate();
  const io::RobiScene scene = io::read_robi_scene(a.scene, a.robi);
  const std::vector<size_t> views = io::select_views(a.config.views, scene, "--views " + a.config.views);
  ThreadLimit threads(a.config.threads);

  eval::SceneEvaluation e;
  if (!a.meshes.empty()) {
    e = eval::evaluate_mesh_files(scene, mesh_files(a.meshes), views, a.truth, a.metrics);
  } else {
    eval::SceneEvaluationConfig c;
    c.methods = fusion::fusion_methods_from_list(a.methods, "--methods " + a.methods);
    c.fusion = a.config;
    c.views = views;
    c.truth = a.truth;
    c.metrics = a.metrics;
    c.convergence_every = a.convergence_every;
    c.mesh_dir = a.mesh_dir;
    c.observation_cache = a.observation_cache;
    if (!c.mesh_dir.empty()) io::create_output_folder(c.mesh_dir, "--mesh-dir");
    e = eval::evaluate_scene(scene, c);
  }
  // The metrics' warnings (wrong units, an empty mesh) were logged when they were found; printing
  // them again here showed each one twice (docs/reliability.md, F8).
  std::cout << report::format_scene_table(e);
  if (!a.json.empty()) {
    nlohmann::json j = e.to_json();
    j["settings"] = to_json(a.config);
    io::write_json_file(a.json, j, 2);
    std::cout << "-> " << a.json << "\n";
  }
}

const RegisterCommand reg("eval", [](CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "accuracy / outliers / completeness of a mesh or of fusions against the truth");
  sub->add_option("scene", a->scene, "ROBI scene folder (simulated or real with GT_Depth_Raw)")->required();
  sub->add_option("--mesh", a->meshes,
                  "evaluate this mesh (.ply, mm, world frame), or several against one truth: a.ply,b.ply or --mesh "
                  "repeated (a path that is an existing file is taken whole, commas and all)");
  sub->add_option("--methods", a->methods, "fuse with these methods and evaluate each, e.g. tsdf,tsdf-wthr,psdf");
  sub->add_option("--json", a->json, "also write the results as JSON");
  sub->add_option("--mesh-dir", a->mesh_dir, "--methods: write <method>.ply into this folder");
  sub->add_option("--convergence-every", a->convergence_every,
                  "--methods: SDF error of the observed band voxels after every N views (Fig. 8); 0 = off")
      ->capture_default_str();
  sub->add_option("--observation-cache", a->observation_cache, "PSDF: per-view cache folder");
  sub->add_option("--camera-dir", a->robi.camera_dir, "folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml when <root>/cam has none");
  sub->add_option("--inlier-distance-mm", a->metrics.inlier_distance_mm, "inlier / outlier distance")
      ->capture_default_str();
  sub->add_option("--sample-spacing-mm", a->truth.sample_spacing_mm, "ground-truth sample spacing")->capture_default_str();
  sub->add_option("--truth-visibility", a->truth_visibility,
                  "simulated truth: a sample counts when, in one view, 'sensor' = left camera, right camera and projector "
                  "see it (SPEC §9), 'left' = the left camera does (the rule before issue 13)")
      ->capture_default_str();
  add_fuse_flags(*sub, a->config);
  sub->remove_option(sub->get_option("--method"));  // --methods names them
  sub->callback([a] { run_eval(*a); });
}, {kDepthRangeFieldFlags, kTruncationBandFieldFlags});

}  // namespace
}  // namespace binfuse::cli
