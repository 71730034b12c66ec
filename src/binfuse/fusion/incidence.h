// Incidence-scaled signed distance (issue 13, Fig. 8): the projective distance F = Z(u) - z_v of
// SPEC §6 / §7 is measured along the viewing ray, so a voxel at Euclidean distance d from a surface
// seen at incidence theta gets F = d / cos(theta). Views from different directions disagree on F by
// that factor; the PSDF reads the disagreement as outliers, the TSDF averages it into its mean.
// Scaling F by cos(theta) = |n . r| (n the depth map's local normal, r the unit ray) turns it into
// an estimate of the Euclidean distance that every view agrees on.
#pragma once

#include <string>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"

namespace binfuse::fusion {

enum class SdfDistance {
  projective,  // F = Z(u) - z_v (SPEC §6, the paper's)
  incidence,   // F cos(theta), cos(theta) from the depth map's normals (this file)
  // F cos(theta) stored, but the truncation band's far side tested on F itself: a view updates
  // voxels at most t behind the surface along its ray, as with the projective distance, where
  // the test on F cos(theta) lets it reach t / cos(theta) behind (issue 13's band test).
  incidence_projective_band,
};
std::string to_string(SdfDistance);
// "projective", "incidence" or "incidence-projective-band"; throws binfuse::Error naming `where` otherwise.
SdfDistance sdf_distance_from_string(const std::string& name, const std::string& where);

// Per pixel cos(theta) = |n . r| of the depth map, n from the central differences of the
// back-projected neighbours (one-sided at holes and borders), clamped below at
// cos(max_incidence_deg) so that grazing pixels cannot shrink F to nothing. Pixels without depth
// or without a neighbour in both image directions get 1 (F unchanged). Rows run in parallel;
// identical for any thread count.
FloatImage incidence_cosine(const DepthImage& depth_mm, const Camera& camera, double max_incidence_deg);

// Throws binfuse::Error naming the field unless 0 <= max_incidence_deg < 90.
void validate_max_incidence(double max_incidence_deg);

}  // namespace binfuse::fusion
