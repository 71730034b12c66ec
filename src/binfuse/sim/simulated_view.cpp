#include "binfuse/sim/simulated_view.h"

#include <tbb/parallel_invoke.h>
#include <tbb/task_group.h>

namespace binfuse::sim {

SimulatedView simulate_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                            const BinConfig& bin, const RenderConfig& render,
                            const MatcherConfig& matcher, uint64_t seed) {
  SimulatedView out;
  TracedView traced = trace_view(scene, rig, T_world_left, render);
  out.range = shift_range_for_bin(rig, T_world_left, bin);
  const ViewImages& img = traced.images;
  const auto expose_pair = [&](Exposure left, Exposure right) {
    tbb::parallel_invoke([&] { expose_image(traced, left, seed); }, [&] { expose_image(traced, right, seed); });
  };
  // OpenCV's MODE_SGBM runs on the calling thread only: the raw and the sprayed matcher are
  // independent, so on two cores they run side by side instead of one after the other, each as
  // soon as its own pair is exposed. The sprayed pair is queued first (an idle thread takes the
  // oldest task) and the raw pair runs here at once, so both matchers start together; visibility
  // and the projector-off pair (which no matcher needs) fill the gap left by whichever matcher
  // finishes first. Each image equals render_view's (same exposure, same noise stream).
  tbb::task_group tasks;
  if (render.sprayed_images)
    tasks.run([&] {
      expose_pair(Exposure::sprayed_left, Exposure::sprayed_right);
      out.sprayed_depth = match_depth(img.sprayed_left, img.sprayed_right, rig, out.range, matcher);
    });
  expose_pair(Exposure::pattern_left, Exposure::pattern_right);
  // Queued only now, so that this thread, waiting on its own exposures, cannot take them first.
  tasks.run([&] {
    out.visibility = compute_visibility(scene, rig.left, T_world_left, img.labels);
    out.right_visible = right_visible_mask(rig, img.exact_depth, img.exact_depth_right);
  });
  if (render.projector_off_images) tasks.run([&] { expose_pair(Exposure::stereo_left, Exposure::stereo_right); });
  out.raw_depth = match_depth(img.pattern_left, img.pattern_right, rig, out.range, matcher);
  tasks.wait();
  out.images = std::move(traced.images);
  return out;
}

}  // namespace binfuse::sim
