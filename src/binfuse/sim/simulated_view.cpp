#include "binfuse/sim/simulated_view.h"

#include <tbb/task_group.h>

namespace binfuse::sim {

SimulatedView simulate_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                            const BinConfig& bin, const RenderConfig& render,
                            const MatcherConfig& matcher, uint64_t seed) {
  SimulatedView out;
  out.images = render_view(scene, rig, T_world_left, render, seed);
  out.range = shift_range_for_bin(rig, T_world_left, bin);
  const ViewImages& img = out.images;
  // OpenCV's MODE_SGBM runs on the calling thread only: the raw and the sprayed matcher are
  // independent, so on two cores they run side by side instead of one after the other. The sprayed
  // matcher is queued first (an idle thread takes the oldest task), visibility second, and the raw
  // matcher runs here at once, so both matchers start immediately and visibility fills the gap
  // left by whichever finishes first.
  tbb::task_group tasks;
  if (render.sprayed_images)
    tasks.run([&] {
      out.sprayed_depth = match_depth(img.sprayed_left, img.sprayed_right, rig, out.range, matcher);
    });
  tasks.run([&] {
    out.visibility = compute_visibility(scene, rig.left, T_world_left, img.labels);
    out.right_visible = right_visible_mask(rig, img.exact_depth, img.exact_depth_right);
  });
  out.raw_depth = match_depth(img.pattern_left, img.pattern_right, rig, out.range, matcher);
  tasks.wait();
  return out;
}

}  // namespace binfuse::sim
