// Where the planner's views come from (issue 15 item 2): candidate poses and, for a chosen one, the
// observation it gives. RobiViewSource plans offline over a captured ROBI scene (real or simulated:
// the dome's views are the candidates, a chosen view's observation is built from its files);
// TwinViewSource takes any poses and renders the chosen one with the digital twin.
#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/io/robi.h"
#include "binfuse/nbv/utility_grid.h"
#include "binfuse/sim/scene.h"
#include "binfuse/sim/simulated_view.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::nbv {

class ViewSource {
 public:
  virtual ~ViewSource() = default;
  virtual size_t size() const = 0;
  virtual std::string name(size_t i) const = 0;
  virtual SensorPose sensor(size_t i) const = 0;
  virtual const Camera& camera() const = 0;  // the left camera's intrinsics
  virtual fusion::Observation observe(size_t i) = 0;
  // The bin interior when the source knows it (simulated scenes: Sim/scene.json), world mm.
  virtual std::optional<Eigen::AlignedBox3d> bin_box() const { return std::nullopt; }
};

// The views of a ROBI scene. Observations as fusion::build_observation (confidence, pi, sigma).
class RobiViewSource final : public ViewSource {
 public:
  // Throws binfuse::Error naming the scene when a view lacks its stereo pattern pair, or a pose is
  // not rigid.
  RobiViewSource(const io::RobiScene& scene, stereo::InlierModel model, fusion::ObservationConfig config = {});
  size_t size() const override { return scene_.views.size(); }
  std::string name(size_t i) const override { return scene_.views.at(i).name; }
  SensorPose sensor(size_t i) const override { return sensors_.at(i); }
  const Camera& camera() const override { return scene_.rig.left; }
  fusion::Observation observe(size_t i) override;
  std::optional<Eigen::AlignedBox3d> bin_box() const override { return bin_; }

 private:
  const io::RobiScene& scene_;
  stereo::InlierModel model_;
  fusion::ObservationConfig config_;
  std::vector<SensorPose> sensors_;
  std::optional<Eigen::AlignedBox3d> bin_;
};

// The bin interior of a simulated scene (Sim/scene.json bin_inner_mm: floor at z = 0, centred on the
// origin), raised by `above_rim_mm` for parts that stick out; nullopt for a real scene.
std::optional<Eigen::AlignedBox3d> simulated_bin_box(const io::RobiScene& scene, double above_rim_mm);

// Any poses, rendered by the digital twin (sim::simulate_view: the pattern pair, the matcher's raw
// depth), then observed like a captured view.
class TwinViewSource final : public ViewSource {
 public:
  TwinViewSource(const sim::RayScene& scene, const StereoRig& rig, const sim::BinConfig& bin, std::vector<Pose> poses,
                 stereo::InlierModel model, sim::RenderConfig render = {}, sim::MatcherConfig matcher = {},
                 uint64_t seed = 1, fusion::ObservationConfig config = {});
  size_t size() const override { return poses_.size(); }
  std::string name(size_t i) const override { return "pose_" + std::to_string(i); }
  SensorPose sensor(size_t i) const override { return sensor_pose(poses_.at(i), rig_.baseline_mm); }
  const Camera& camera() const override { return rig_.left; }
  fusion::Observation observe(size_t i) override;

 private:
  const sim::RayScene& scene_;
  StereoRig rig_;
  sim::BinConfig bin_;
  std::vector<Pose> poses_;
  stereo::InlierModel model_;
  sim::RenderConfig render_;
  sim::MatcherConfig matcher_;
  uint64_t seed_;
  fusion::ObservationConfig config_;
};

}  // namespace binfuse::nbv
