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
  // Labels (0 bin, k Object_k) of every surface the ray crosses (each label once), appended to
  // `labels`. Used for visibility fractions (what a pixel would show without occluders).
  void all_labels(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                  std::vector<int>& labels) const;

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
  std::vector<Material> materials_;
  int num_objects_ = 0;
};

}  // namespace binfuse::sim
