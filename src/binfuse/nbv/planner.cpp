#include "binfuse/nbv/planner.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"

namespace binfuse::nbv {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void PlanConfig::validate(size_t candidates) const {
  require(candidates > 0, "there are no candidate views", "candidates", "give at least one view to plan over");
  require(budget_views >= 1 && budget_views <= candidates,
          "the budget of " + std::to_string(budget_views) + " views is outside 1.." + std::to_string(candidates) +
              " (the number of candidates)",
          "budget_views", "choose a budget between 1 and the number of candidate views");
  require(!start_view || *start_view < candidates,
          "the start view " + (start_view ? std::to_string(*start_view) : std::string()) + " is not a candidate (0.." +
              std::to_string(candidates - 1) + ")",
          "start_view", "give the index of one of the candidate views");
  utility.validate();
}

Eigen::AlignedBox3d roi_of_observation(const fusion::Observation& obs, double margin_mm) {
  Eigen::AlignedBox3d box;
  for (int y = 0; y < obs.depth_mm.rows; ++y)
    for (int x = 0; x < obs.depth_mm.cols; ++x)
      if (const float z = obs.depth_mm(y, x); is_valid_depth(z)) box.extend(obs.T_world_camera * obs.camera.backproject(x, y, z));
  require(!box.isEmpty(), "the start view " + obs.name + " has no depth, so it gives no region to plan for",
          "roi_mm", "give the region (--roi-mm) or start from a view that sees the bin");
  return Eigen::AlignedBox3d(box.min() - Eigen::Vector3d::Constant(margin_mm), box.max() + Eigen::Vector3d::Constant(margin_mm));
}

Plan plan_views(ViewSource& source, PlanVolume volume, const MatchModel& model, const PlanConfig& config,
                const std::function<void(const PlanStep&)>& on_step) {
  const size_t n = source.size();
  config.validate(n);
  volume.integration.validate();
  std::vector<SensorPose> sensors(n);
  for (size_t i = 0; i < n; ++i) {
    sensors[i] = source.sensor(i);
    require(is_rigid(sensors[i].T_world_left.matrix()), "the pose of candidate " + source.name(i) + " is not a rigid transform",
            "candidate " + source.name(i), "give rotations with orthonormal columns and det +1, translations in mm");
  }
  const Camera& camera = source.camera();
  const size_t start = config.start_view.value_or(0);

  Plan plan;
  auto t0 = std::chrono::steady_clock::now();
  fusion::Observation obs = source.observe(start);
  const double first_observe = seconds_since(t0);
  plan.roi_mm = config.roi_mm ? *config.roi_mm : source.bin_box() ? *source.bin_box() : roi_of_observation(obs, 10.0);
  UtilityGrid ugrid(plan.roi_mm, volume.grid.config(), volume.integration.truncation_mm, volume.psdf.kappa,
                    model.overall_rate(), config.utility);
  volume.psdf.truncation_mm = volume.integration.truncation_mm;
  plan.initial_uncertainty_bits = ugrid.uncertainty_bits();

  std::vector<uint8_t> taken(n, 0);
  std::vector<uint8_t> warned(n, 0);
  double uncertainty = plan.initial_uncertainty_bits;
  auto fuse = [&](size_t view, PlanStep& step) {
    const auto t = std::chrono::steady_clock::now();
    const fusion::PsdfPolicy policy(volume.psdf, obs.sigma_mm, obs.inlier_probability);
    const fusion::IntegrationStats stats =
        fusion::integrate(volume.grid, obs.depth_mm, obs.camera, obs.T_world_camera, volume.integration, policy);
    ugrid.carve(obs.depth_mm, obs.camera, obs.T_world_camera, obs.sigma_mm);
    ugrid.refresh(volume.grid, stats.touched_block_keys);
    const double after = ugrid.uncertainty_bits();
    step.view = view;
    step.name = source.name(view);
    step.realised_bits = uncertainty - after;
    step.uncertainty_bits = after;
    step.integrate_seconds = seconds_since(t);
    uncertainty = after;
    taken[view] = 1;
    plan.steps.push_back(step);
    if (on_step) on_step(step);
  };

  PlanStep first;
  first.utility = view_utility(ugrid, model, camera, sensors[start]);
  first.predicted_bits = first.utility.utility_bits;
  first.observe_seconds = first_observe;
  fuse(start, first);
  plan.tau_mm = ugrid.tau_mm();

  while (plan.steps.size() < config.budget_views) {
    PlanStep step;
    auto t = std::chrono::steady_clock::now();
    std::vector<size_t> open;
    std::vector<SensorPose> poses;
    for (size_t i = 0; i < n; ++i) {
      if (taken[i]) continue;
      bool far = true;
      for (const PlanStep& s : plan.steps)
        far = far && (sensors[i].T_world_left.translation() - sensors[s.view].T_world_left.translation()).norm() >=
                         config.utility.min_baseline_mm;
      if (!far) continue;
      open.push_back(i);
      poses.push_back(sensors[i]);
    }
    const std::vector<ViewUtility> scores = view_utilities(ugrid, model, camera, poses);
    size_t best = open.size();
    for (size_t k = 0; k < open.size(); ++k) {
      if (scores[k].rays_in_roi == 0) {
        if (!warned[open[k]]) plan.warnings.push_back("candidate " + source.name(open[k]) + " sees nothing of the region");
        warned[open[k]] = 1;
        continue;
      }
      if (best == open.size() || scores[k].utility_bits > scores[best].utility_bits) best = k;
    }
    step.choose_seconds = seconds_since(t);
    if (best == open.size()) {
      plan.warnings.push_back("stopped after " + std::to_string(plan.steps.size()) +
                              " views: no remaining candidate sees the region" +
                              (config.utility.min_baseline_mm > 0 ? " at the minimum baseline" : ""));
      break;
    }
    step.utility = scores[best];
    step.predicted_bits = scores[best].utility_bits;
    t = std::chrono::steady_clock::now();
    obs = source.observe(open[best]);
    step.observe_seconds = seconds_since(t);
    fuse(open[best], step);
  }
  return plan;
}

}  // namespace binfuse::nbv
