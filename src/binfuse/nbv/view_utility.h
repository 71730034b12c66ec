// The view-utility model (issue 15 item 1, docs/nbv.md): how much a view from a candidate pose is
// expected to teach the volume. Rays of the candidate's left camera (every ray_stride_px-th pixel)
// are cast through the utility grid: each collects the gain of the cells it crosses (unknown cells,
// observed cells by their voxels' expected information; free cells nothing), scaled by the number of
// cells its s x s pixels cover at that distance ((s t / f)^2 / cell^2), until the first surface
// cell (a real surface stops the sensor's ray, whatever the volume's belief), or after
// unknown_depth_mm of unknown cells, or where it leaves the region. The ray's gain is weighted by
// the chance of a good match where it ends: the end must be visible to the right camera and to the
// projector (visibility rays through the grid, blocked by surface cells) and the match model gives
// the chance from the incidence and specular angles there; a ray that ends in unknown space gets the
// model's overall rate.
#pragma once
#include <string>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/nbv/match_model.h"
#include "binfuse/nbv/utility_grid.h"

namespace binfuse::nbv {

struct ViewUtility {
  double utility_bits = 0.0;     // the expected gain: sum over rays of weight x gain
  double unweighted_bits = 0.0;  // the same without the match weights
  size_t rays = 0;               // cast
  size_t rays_in_roi = 0;        // that reach the region of interest
  size_t rays_ending_on_surface = 0;
  size_t rays_occluded = 0;      // ending on a surface that the right camera or the projector cannot see
  double mean_match = 0.0;       // mean weight over the rays ending on a visible surface
};

// The utility of one candidate (camera: the left camera's intrinsics). Thread-safe (read only).
ViewUtility view_utility(const UtilityGrid& grid, const MatchModel& model, const Camera& camera, const SensorPose& pose);

// Every candidate, in parallel (TBB); out[i] for candidates[i].
std::vector<ViewUtility> view_utilities(const UtilityGrid& grid, const MatchModel& model, const Camera& camera,
                                        const std::vector<SensorPose>& candidates);

}  // namespace binfuse::nbv
