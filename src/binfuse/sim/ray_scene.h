// Embree 3 scene of a SimScene (SPEC §11): one triangle geometry per object (world coordinates)
// plus the bin, with what shading needs per triangle (world face normal, material). Ray queries
// are thread-safe; the scene is immutable after construction.
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "binfuse/sim/material.h"
#include "binfuse/sim/scene.h"

namespace binfuse::sim {

struct RayHit {
  bool hit = false;
  double t = 0.0;              // ray parameter (the direction need not be unit length)
  int label = -1;              // -1 nothing, 0 bin, k = Object_k
  int material = -1;           // index into RayScene::materials()
  Eigen::Vector3d normal{0, 0, 1};  // world face normal, facing the ray origin
};

class RayScene {
 public:
  explicit RayScene(const SimScene& scene);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Nearest hit along origin + t dir, t in (t_near, t_far).
  RayHit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_near = 0.0,
                   double t_far = 1e30) const;
  // True when something lies on the segment origin + t dir, t in (t_near, t_far).
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_near,
                double t_far) const;
  // Labels k (Object_k, k >= 1) of every object the ray crosses (each label once), appended to
  // `labels`; the bin and the table are not reported. Used for visibility fractions (what a pixel
  // would show without occluders). `scratch` is reused between calls (no allocation per ray).
  void object_labels(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                     std::vector<int>& labels, std::vector<unsigned>& scratch) const;

  // Global material table: index 0 is the bin, 1 the table; then every part's materials in order.
  const std::vector<Material>& materials() const { return materials_; }
  int num_objects() const { return num_objects_; }
  // The Embree scene, for benchmarks that compare against raw rtcIntersect1.
  RTCScene handle() const { return scene_; }

 private:
  struct Geometry {
    int label;
    std::vector<Eigen::Vector3f> face_normals;
    std::vector<int> materials;  // global material id per triangle
  };
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<Geometry> geometries_;  // indexed by Embree geomID
  // The objects alone, for object_labels: its rays then never walk the bin, the table or the
  // empty space behind the parts (the bin's and table's hits were half of them and all ignored).
  RTCScene objects_scene_ = nullptr;
  std::vector<int> object_scene_labels_;  // label per geomID of objects_scene_
  std::vector<Material> materials_;
  int num_objects_ = 0;
};

}  // namespace binfuse::sim
