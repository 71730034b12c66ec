// Next-best-view planning of one ROBI scene (the library behind `binfuse nbv`): the scene's captured
// views are the candidates (offline planning, issue 15 item 2), each chosen view is fused into a PSDF
// volume with the given method settings, and the plan and the fused mesh come back.
#pragma once
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/io/robi.h"
#include "binfuse/nbv/planner.h"

namespace binfuse::nbv {

struct ScenePlanConfig {
  PlanConfig plan;
  // The PSDF fusion (method psdf / psdf-const-pi / psdf-const-tau, grid, truncation, kappa, surface
  // gate of the mesh, inlier model file; empty = built-in).
  fusion::MethodConfig fusion = [] {
    fusion::MethodConfig m;
    m.method = fusion::FusionMethod::Psdf;
    return m;
  }();
  std::filesystem::path match_model;  // empty = MatchModel::built_in()
  std::string start_view;             // a view name; empty = plan.start_view or the first view
  // Throws binfuse::Error naming the field: a TSDF method (the planner needs the PSDF's statistics),
  // and PlanConfig / MethodConfig's checks.
  void validate() const;
};

struct ScenePlan {
  Plan plan;
  Mesh mesh;                 // the PSDF of the chosen views, meshed with the method's surface gate
  std::string match_model;   // its provenance
};

ScenePlan plan_robi_scene(const io::RobiScene& scene, const ScenePlanConfig& config,
                          const std::function<void(const PlanStep&)>& on_step = {});

// plan.json: {"scene", "budget_views", "roi_mm": [min, max], "tau_mm", "initial_uncertainty_bits",
// "match_model", "steps": [{"view", "index", "predicted_bits", "realised_bits", "uncertainty_bits",
// "rays", "rays_in_roi", "rays_ending_on_surface", "rays_occluded", "mean_match", "choose_s",
// "observe_s", "integrate_s"}], "warnings"}.
nlohmann::json plan_to_json(const ScenePlan& plan, const std::string& scene, size_t budget_views);

}  // namespace binfuse::nbv
