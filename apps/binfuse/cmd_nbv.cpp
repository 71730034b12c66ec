// binfuse nbv: next-best-view planning over a ROBI scene's captured views (issue 15, docs/nbv.md):
// greedy by the PSDF's expected information gain weighted by the match model, fusing each chosen
// view; writes the plan (chosen views in order, predicted and realised gain of each) and the mesh.
#include <fmt/format.h>

#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/number_list.h"
#include "binfuse/io/ply.h"
#include "binfuse/nbv/scene_plan.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {
namespace {

struct NbvArgs {
  std::string scene, out, mesh, roi;
  io::RobiReadOptions robi;
  size_t budget = 12;
  FuseConfig config;
  nbv::ScenePlanConfig plan;
};

void run_nbv(NbvArgs& a) {
  a.config.validate();
  // The outputs are checked before the planning (docs/reliability.md F3: a bad --mesh used to fail
  // after the plan had been written over an existing one).
  io::check_output_file(a.out, "--out", {".json"});
  if (!a.mesh.empty()) io::check_output_file(a.mesh, "--mesh", {".ply"});
  ThreadLimit threads(a.config.threads);
  a.plan.fusion = a.config;
  a.plan.plan.budget_views = a.budget;
  if (!a.roi.empty()) {
    const auto v = io::parse_numbers(a.roi, 6, "--roi-mm", "give x0,y0,z0,x1,y1,z1 in mm (world frame)");
    a.plan.plan.roi_mm = Eigen::AlignedBox3d(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
  }
  const io::RobiScene scene = io::read_robi_scene(a.scene, a.robi);
  const nbv::ScenePlan p = nbv::plan_robi_scene(scene, a.plan, [](const nbv::PlanStep& s) {
    std::cout << fmt::format("{:>10}  predicted {:>12.0f} bits  realised {:>12.0f} bits  choose {:.2f} s  observe {:.2f} s  fuse {:.2f} s\n",
                             s.name, s.predicted_bits, s.realised_bits, s.choose_seconds, s.observe_seconds,
                             s.integrate_seconds)
              << std::flush;
  });
  for (const auto& w : p.plan.warnings) std::cerr << "warning: " << w << "\n";
  io::write_json_file(a.out, nbv::plan_to_json(p, scene.scene_dir.string(), a.budget), 2);
  std::cout << "-> " << a.out << "\n";
  if (!a.mesh.empty()) {
    io::write_ply(a.mesh, p.mesh);
    std::cout << "-> " << a.mesh << " (" << p.mesh.vertices.size() << " vertices)\n";
  }
}

const RegisterCommand reg("nbv", [](CLI::App& app) {
  auto a = std::make_shared<NbvArgs>();
  a->config.method = fusion::FusionMethod::Psdf;
  CLI::App* sub = app.add_subcommand("nbv", "plan the next best views of a ROBI scene from the PSDF's uncertainty");
  sub->add_option("scene", a->scene, "ROBI scene folder (its views are the candidates)")->required();
  sub->add_option("--budget", a->budget, "views to fuse in all, the start view included")->capture_default_str();
  sub->add_option("--out", a->out, "the plan (JSON)")->required();
  sub->add_option("--mesh", a->mesh, "also write the PSDF mesh of the chosen views (.ply)");
  sub->add_option("--start", a->plan.start_view, "start view (a name from list.txt; default: the first)");
  sub->add_option("--min-baseline-mm", a->plan.plan.utility.min_baseline_mm,
                  "a chosen camera centre is at least this far from every other chosen one")
      ->capture_default_str();
  sub->add_option("--roi-mm", a->roi, "region to plan for, x0,y0,z0,x1,y1,z1 (default: the simulated bin, else the start view's points)");
  sub->add_option("--ray-stride-px", a->plan.plan.utility.ray_stride_px, "candidate rays: every Nth pixel")
      ->capture_default_str();
  sub->add_option("--match-model", a->plan.match_model, "match model JSON (default: built-in)");
  sub->add_option("--camera-dir", a->robi.camera_dir, "folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml when <root>/cam has none");
  add_fuse_flags(*sub, a->config);
  sub->remove_option(sub->get_option("--views"));  // the planner chooses them
  sub->callback([a] { run_nbv(*a); });
}, {{"budget_views", "--budget"}, {"start_view", "--start"}, kDepthRangeFieldFlags,
    kTruncationBandFieldFlags});

}  // namespace
}  // namespace binfuse::cli
