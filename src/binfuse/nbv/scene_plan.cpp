#include "binfuse/nbv/scene_plan.h"

#include "binfuse/core/error.h"
#include "binfuse/fusion/marching_cubes.h"

namespace binfuse::nbv {

void ScenePlanConfig::validate() const {
  require(fusion::is_psdf(fusion.method),
          "next-best-view planning needs the PSDF's per-voxel statistics; method " + fusion::to_string(fusion.method) +
              " has none",
          "method", "use psdf (the default), psdf-const-pi or psdf-const-tau");
  fusion.validate();
  plan.utility.validate();
}

ScenePlan plan_robi_scene(const io::RobiScene& scene, const ScenePlanConfig& config,
                          const std::function<void(const PlanStep&)>& on_step) {
  config.validate();
  PlanConfig plan = config.plan;
  if (!config.start_view.empty()) {
    plan.start_view.reset();
    for (size_t i = 0; i < scene.views.size(); ++i)
      if (scene.views[i].name == config.start_view) plan.start_view = i;
    require(plan.start_view.has_value(), "the scene has no view named '" + config.start_view + "'", "start_view",
            "give a name from the scene's list.txt, e.g. view_0");
  }
  plan.validate(scene.views.size());
  const stereo::InlierModel inliers = config.fusion.inlier_model.empty()
                                          ? stereo::InlierModel::builtin_default()
                                          : stereo::InlierModel::load(config.fusion.inlier_model);
  const MatchModel match = config.match_model.empty() ? MatchModel::built_in() : MatchModel::load(config.match_model);
  RobiViewSource source(scene, inliers);
  fusion::SparseGrid<fusion::PsdfVoxel> grid(config.fusion.grid);
  ScenePlan out;
  out.plan = plan_views(source, {grid, config.fusion.psdf_config(), config.fusion.integration}, match, plan, on_step);
  out.mesh = fusion::extract_mesh(grid, fusion::PsdfSurface{static_cast<float>(config.fusion.sigma_threshold_mm),
                                                            static_cast<float>(config.fusion.inlier_threshold)});
  out.match_model = match.trained_on;
  return out;
}

nlohmann::json plan_to_json(const ScenePlan& p, const std::string& scene, size_t budget_views) {
  nlohmann::json steps = nlohmann::json::array();
  for (const PlanStep& s : p.plan.steps)
    steps.push_back({{"view", s.name},
                     {"index", s.view},
                     {"predicted_bits", s.predicted_bits},
                     {"realised_bits", s.realised_bits},
                     {"uncertainty_bits", s.uncertainty_bits},
                     {"rays", s.utility.rays},
                     {"rays_in_roi", s.utility.rays_in_roi},
                     {"rays_ending_on_surface", s.utility.rays_ending_on_surface},
                     {"rays_occluded", s.utility.rays_occluded},
                     {"mean_match", s.utility.mean_match},
                     {"choose_s", s.choose_seconds},
                     {"observe_s", s.observe_seconds},
                     {"integrate_s", s.integrate_seconds}});
  const auto& r = p.plan.roi_mm;
  return {{"scene", scene},
          {"budget_views", budget_views},
          {"roi_mm", {{r.min().x(), r.min().y(), r.min().z()}, {r.max().x(), r.max().y(), r.max().z()}}},
          {"tau_mm", p.plan.tau_mm},
          {"initial_uncertainty_bits", p.plan.initial_uncertainty_bits},
          {"match_model", p.match_model},
          {"mesh_vertices", p.mesh.vertices.size()},
          {"steps", steps},
          {"warnings", p.plan.warnings}};
}

}  // namespace binfuse::nbv
