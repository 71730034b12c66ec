// What `binfuse uncertainty` reports of one view's geometric uncertainty (SPEC §5): the median
// sigma over the pixels with an estimate, and the estimator's counts as JSON.
#pragma once

#include <nlohmann/json.hpp>

#include "binfuse/core/image.h"
#include "binfuse/geometry/geometric_uncertainty.h"

namespace binfuse::geometry {

// The median of sigma over the pixels with an estimate (sigma > 0), mm: for n of them the
// (n/2)-th smallest from 0 (the upper one of the middle two for even n), not their mean; 0 when none.
double median_sigma_mm(const FloatImage& sigma_mm);

// {points, estimated, too_few_neighbours, degenerate, ill_conditioned, window_limited,
// negative_clamped, floored}.
nlohmann::json to_json(const GeometricUncertaintyStats& stats);

}  // namespace binfuse::geometry
