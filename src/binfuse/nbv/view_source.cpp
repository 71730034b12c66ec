#include "binfuse/nbv/view_source.h"

#include <filesystem>

#include "binfuse/core/error.h"
#include "binfuse/io/sim_scene_file.h"

namespace binfuse::nbv {

std::optional<Eigen::AlignedBox3d> simulated_bin_box(const io::RobiScene& scene, double above_rim_mm) {
  const auto inner = io::read_sim_bin_inner_mm(scene.scene_dir);
  if (!inner) return std::nullopt;
  // The floor surface (z = 0) lies inside the box, so rays stop on it.
  return Eigen::AlignedBox3d(Eigen::Vector3d(-inner->x() / 2, -inner->y() / 2, -2.0),
                             Eigen::Vector3d(inner->x() / 2, inner->y() / 2, inner->z() + above_rim_mm));
}

RobiViewSource::RobiViewSource(const io::RobiScene& scene, stereo::InlierModel model, fusion::ObservationConfig config)
    : scene_(scene), model_(std::move(model)), config_(std::move(config)) {
  for (size_t i = 0; i < scene.views.size(); ++i) {
    const io::RobiView& v = scene.views[i];
    require(v.has_pattern, "view " + v.name + " has no StereoPattern pair, which its PSDF observation needs",
            scene.scene_dir.string(), "plan over a scene captured (or simulated) with the projector on");
    const Pose* right = v.T_world_right ? &*v.T_world_right : nullptr;
    sensors_.push_back(sensor_pose(v.T_world_camera, scene.rig.baseline_mm, right));
  }
  bin_ = simulated_bin_box(scene, 40.0);
}

fusion::Observation RobiViewSource::observe(size_t i) { return fusion::build_observation(scene_, i, model_, config_); }

TwinViewSource::TwinViewSource(const sim::RayScene& scene, const StereoRig& rig, const sim::BinConfig& bin,
                               std::vector<Pose> poses, stereo::InlierModel model, sim::RenderConfig render,
                               sim::MatcherConfig matcher, uint64_t seed, fusion::ObservationConfig config)
    : scene_(scene), rig_(rig), bin_(bin), poses_(std::move(poses)), model_(std::move(model)),
      render_(std::move(render)), matcher_(std::move(matcher)), seed_(seed), config_(std::move(config)) {
  rig_.validate("twin view source rig");
  for (size_t i = 0; i < poses_.size(); ++i)
    require(is_rigid(poses_[i].matrix()), "candidate pose " + std::to_string(i) + " is not a rigid transform",
            "candidate poses", "give rotations with orthonormal columns and det +1, translations in mm");
  render_.projector_off_images = false;
  render_.sprayed_images = false;
}

fusion::Observation TwinViewSource::observe(size_t i) {
  const sim::SimulatedView view = sim::simulate_view(scene_, rig_, poses_.at(i), bin_, render_, matcher_, seed_ + i);
  fusion::StereoFrame frame;
  frame.name = name(i);
  frame.depth_mm = view.raw_depth;
  frame.T_world_camera = poses_[i];
  frame.left = view.images.pattern_left;
  frame.right = view.images.pattern_right;
  return fusion::build_observation(frame, rig_, model_, config_);
}

}  // namespace binfuse::nbv
