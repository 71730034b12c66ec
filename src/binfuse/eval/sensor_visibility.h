// What an active stereo sensor can measure (SPEC §9): a surface point is measurable in a view only
// when the left camera, the right camera and the projector all see it. This file holds the exact
// line-of-sight test for one eye (a camera or the projector) against the true scene: an Embree
// occlusion ray from the point to the eye's centre, so the test has no pixel discretisation.
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/mesh.h"
#include "binfuse/core/pose.h"

namespace binfuse::eval {

// An immutable Embree scene of a triangle mesh (world mm) for occlusion rays; thread-safe queries.
class OcclusionScene {
 public:
  // Throws binfuse::Error when the mesh is invalid or Embree cannot start.
  explicit OcclusionScene(const Mesh& mesh);
  ~OcclusionScene();
  OcclusionScene(const OcclusionScene&) = delete;
  OcclusionScene& operator=(const OcclusionScene&) = delete;

  // For `count` segments origins[i] -> ends[i]: is_free[i] = 1 when nothing of the mesh lies on
  // the segment, else 0. Batched through rtcOccluded1M (one call per batch, not per ray).
  void segments_free(const Eigen::Vector3f* origins, const Eigen::Vector3f* ends, size_t count,
                     uint8_t* is_free) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// One eye of the sensor in one view.
struct Eye {
  Pose T_world_eye;               // the eye's frame (OpenCV: z forward), world mm
  const Camera* camera = nullptr; // a camera: the point must project into its image; nullptr: the
                                  // projector, which lights the whole half-space in front of it
                                  // (as the simulator's projector does: no frustum)
};

struct LineOfSightConfig {
  // Rays start this far off the surface, along the normal turned to the reference viewpoint, so a
  // point does not occlude itself (the simulator's renderer offsets its shadow rays by the same
  // 0.01 mm).
  double surface_offset_mm = 0.01;
};

// Clears keep[i] (for the i with keep[i] != 0) unless the eye sees points[i]: the point lies in
// front of the eye (and inside its image for a camera), the eye is on the side of the surface that
// faces `reference_viewpoint` (the left camera centre: the side the left camera measured; normals
// need not be oriented), and the segment from the offset point to the eye centre is free.
// points, normals and keep have one entry per sample; TBB-parallel, rays batched. Returns the
// number of rays cast.
size_t keep_seen_by_eye(const OcclusionScene& scene, const std::vector<Eigen::Vector3f>& points,
                      const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& reference_viewpoint,
                      const Eye& eye, const LineOfSightConfig& config, std::vector<uint8_t>& keep);

}  // namespace binfuse::eval
