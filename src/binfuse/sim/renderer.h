// Active-stereo renderer (SPEC §11): left and right 8-bit images of a RayScene with the projector
// on (ROBI StereoPattern/) and off (Stereo/), the same pair with every part sprayed matte (input of
// GT_Depth_Raw), and the left camera's exact depth, object labels and material ids.
// Physics per pixel: camera ray -> first surface; projector irradiance = dot pattern x 1/r^2 x
// cos(incidence), zero in the projector's shadow (shadow ray); BRDF = Lambertian + GGX microfacet
// lobe (Smith G, Schlick F); for glossy materials one mirror bounce that adds the projector-lit
// radiance of the surface seen in the mirror direction; ambient room light; then the sensor.
#pragma once

#include <cstdint>

#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/sim/projector.h"
#include "binfuse/sim/ray_scene.h"
#include "binfuse/sim/sensor.h"

namespace binfuse::sim {

struct RenderConfig {
  ProjectorConfig projector;
  SensorConfig sensor;
  double surface_offset_mm = 0.01;  // secondary rays start this far off the surface (self-hits)
  bool mirror_bounce = true;        // one mirror bounce for glossy materials
  bool projector_off_images = true; // render Stereo/ (projector off)
  bool sprayed_images = true;       // render the sprayed (all matte) pair
  void validate() const;
};

struct ViewImages {
  GrayImage pattern_left, pattern_right;  // projector on
  GrayImage stereo_left, stereo_right;    // projector off (empty unless projector_off_images)
  GrayImage sprayed_left, sprayed_right;  // projector on, parts matte (empty unless sprayed_images)
  DepthImage exact_depth;  // left camera, mm along the optical axis, 0 = no surface
  DepthImage exact_depth_right;  // the same for the right camera
  LabelImage labels;       // left camera: -1 nothing, 0 bin, k = Object_k
  cv::Mat_<uint8_t> material_ids;  // left camera: 0 nothing, 1 + RayScene material index
  uint64_t rays_cast = 0;          // camera, shadow and mirror rays of both cameras
};

// The projector's pose: between the cameras (half the baseline along the left camera's x axis),
// looking the same way.
Pose projector_pose(const StereoRig& rig, const Pose& T_world_left);
// The right camera's pose for a rectified rig (SPEC §2.1): translated by the baseline along x.
Pose right_camera_pose(const StereoRig& rig, const Pose& T_world_left);

// Renders one view. `seed` selects the sensor noise (images are identical for any thread count).
ViewImages render_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                       const RenderConfig& config, uint64_t seed);

// render_view in its two steps, for callers that start work on one pair while another is still
// being exposed. First the trace: both cameras' radiance before the sensor (one ray per pixel for
// all three pairs) and the truth images.
struct TracedView {
  ViewImages images;  // truth images and rays_cast; the exposures are filled by expose_image
  FloatImage left_on, right_on, left_off, right_off, left_sprayed, right_sprayed;  // radiance
  RenderConfig config;
};
TracedView trace_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                      const RenderConfig& config);
// Then the exposures: each writes one image of view.images (empty radiance: left empty, as
// render_view leaves the pairs a configuration does not ask for). They are independent and may
// run concurrently; each equals render_view's image for the same seed.
enum class Exposure { pattern_left, pattern_right, stereo_left, stereo_right, sprayed_left, sprayed_right };
void expose_image(TracedView& view, Exposure which, uint64_t seed);

// Left pixels whose surface point the right camera also sees (255) - the only ones a matcher can
// match: the point's right pixel (SPEC §2.1 rig formula) lies in the image and the right camera's
// exact depth there is the point's depth (within tolerance_mm), i.e. it is not occluded.
cv::Mat_<uint8_t> right_visible_mask(const StereoRig& rig, const DepthImage& exact_left,
                                     const DepthImage& exact_right, double tolerance_mm = 1.0);

// Exact depth (mm along the optical axis, 0 = none) and labels of one camera, by ray casting.
void render_truth(const RayScene& scene, const Camera& camera, const Pose& T_world_camera,
                  DepthImage& depth, LabelImage& labels);

// Per object k (index k, 0 unused): pixels where the object lies on the camera ray (ignoring
// occluders) and pixels where it is the first surface; visib_fract = visible / projected (BOP).
struct Visibility {
  std::vector<int64_t> projected_px;
  std::vector<int64_t> visible_px;
  double fraction(int object) const;
};
Visibility compute_visibility(const RayScene& scene, const Camera& camera, const Pose& T_world_camera,
                              const LabelImage& labels);

}  // namespace binfuse::sim
