// Greedy next-best-view planning (issue 15 item 2, docs/nbv.md): start from one view, then until the
// budget is spent, score every candidate not yet taken with the view-utility model, take the best
// (ties: the lowest index), fuse its observation into the PSDF and update the utility grid (carve
// its free space, refresh the blocks it touched). Each step records the predicted gain (the chosen
// candidate's utility) and the realised one (the fall of the grid's uncertainty_bits()).
#pragma once
#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/sparse_grid.h"
#include "binfuse/nbv/match_model.h"
#include "binfuse/nbv/view_source.h"
#include "binfuse/nbv/view_utility.h"

namespace binfuse::nbv {

struct PlanConfig {
  size_t budget_views = 12;           // views fused in all, the start view included
  std::optional<size_t> start_view;   // default 0 (ROBI and the simulator: the top-centre view)
  // The region planned for; default the source's bin box, else the start view's points (its
  // bounding box, 10 mm larger on every side).
  std::optional<Eigen::AlignedBox3d> roi_mm;
  UtilityConfig utility;
  void validate(size_t candidates) const;  // Error naming the field (budget 0 or above the candidates, ...)
};

struct PlanStep {
  size_t view = 0;
  std::string name;
  double predicted_bits = 0.0;   // the utility it was chosen by (the start view: on the empty grid)
  double realised_bits = 0.0;    // uncertainty before - after fusing it
  double uncertainty_bits = 0.0; // after
  ViewUtility utility;
  double choose_seconds = 0.0;   // scoring every remaining candidate
  double observe_seconds = 0.0;  // building the observation (confidence, pi, sigma)
  double integrate_seconds = 0.0;  // PSDF integration + utility grid update
};

struct Plan {
  std::vector<PlanStep> steps;
  std::vector<std::string> warnings;  // candidates that see nothing of the region, early stops
  Eigen::AlignedBox3d roi_mm;
  double initial_uncertainty_bits = 0.0;
  double tau_mm = 0.0;                // the predicted observation sigma used
};

// The PSDF volume the plan fuses into (the push API: the caller owns it and meshes it afterwards).
struct PlanVolume {
  fusion::SparseGrid<fusion::PsdfVoxel>& grid;
  fusion::PsdfConfig psdf;               // variant, kappa, truncation (= integration.truncation_mm)
  fusion::IntegrationConfig integration;
};

// Throws binfuse::Error naming the field or candidate for a budget of 0 or above the candidates, a
// start view out of range, a candidate pose that is not rigid, or an unusable ROI. Candidates whose
// rays all miss the region are skipped with a warning naming them. `on_step` (optional) is called
// after each step.
Plan plan_views(ViewSource& source, PlanVolume volume, const MatchModel& model, const PlanConfig& config,
                const std::function<void(const PlanStep&)>& on_step = {});

// The start view's region when none is given: the bounding box of its world points, grown by margin.
Eigen::AlignedBox3d roi_of_observation(const fusion::Observation& observation, double margin_mm);

}  // namespace binfuse::nbv
