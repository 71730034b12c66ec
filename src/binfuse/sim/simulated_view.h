// One view of the scene generator (SPEC §11): the rendered pairs (pattern, projector off, sprayed:
// one ray trace per camera serves all three), raw depth from the pattern pair and sprayed depth from
// the sprayed pair (the same matcher), the visibility fractions and the right-visible mask. The
// generator writes these; bench_sim times this function, so its per-view row is exactly the
// generator's per-view computation (disk writes aside).
#pragma once

#include <cstdint>

#include "binfuse/sim/matcher.h"
#include "binfuse/sim/renderer.h"

namespace binfuse::sim {

struct SimulatedView {
  ViewImages images;
  ShiftRange range;                  // the view's working volume (shift_range_for_bin)
  DepthImage raw_depth;              // matcher on the pattern pair (Ensenso/Depth)
  DepthImage sprayed_depth;          // matcher on the sprayed pair (GT_Depth_Raw); empty without it
  Visibility visibility;             // left camera, per object
  cv::Mat_<uint8_t> right_visible;   // right_visible_mask of the two exact depths
};

// Renders and matches one view. The two matchers (single-threaded StereoSGBM each) and the
// visibility pass run as concurrent tasks; every output is computed as on its own, so the results
// are identical for any thread count.
SimulatedView simulate_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                            const BinConfig& bin, const RenderConfig& render,
                            const MatcherConfig& matcher, uint64_t seed);

}  // namespace binfuse::sim
