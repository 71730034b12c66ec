// The capture dome of ROBI (SPEC §2.1, §11 "Views"): camera poses on rings of constant elevation
// around the bin centre, visited in a robot-like serpentine sweep, the first view straight above
// the bin (the top-centre view). Full bins: 88 views over 45-90 degrees of elevation; low bins: 42
// views over 65-90 degrees; distances 400-520 mm. Optional calibration noise on the recorded poses.
// World frame: bin floor (inside) at z = 0, bin centre at x = y = 0, z up.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "binfuse/core/pose.h"

namespace binfuse::sim {

struct DomeConfig {
  int num_views = 88;               // including the top-centre view
  double min_elevation_deg = 45.0;  // lowest ring
  double max_elevation_deg = 90.0;  // the top-centre view
  int num_rings = 6;                // rings below the top view
  double min_distance_mm = 400.0;   // camera to target
  double max_distance_mm = 520.0;
  Eigen::Vector3d target_mm{0.0, 0.0, 20.0};  // the point the cameras look at (bin centre)
  // Where the target appears in the left image, as normalised image coordinates ((u - cx) / fx,
  // (v - cy) / fy). The Ensenso's left principal point (379, 509) is far left of the image centre
  // (640, 512), so aiming the optical axis at the bin would put the bin at the left edge; the
  // default puts the target at the left image's centre, as a robot operator would.
  Eigen::Vector2d target_direction{(640.0 - 379.326874) / 1083.097046, (512.0 - 509.437195) / 1083.097046};
  // Calibration noise on the recorded poses (0 = off). ROBI reports about 0.26 mm closest-point
  // residual after calibration; 0.15 mm and 0.02 degrees per axis give about that at 450 mm.
  double pose_noise_translation_mm = 0.0;
  double pose_noise_rotation_deg = 0.0;
  uint64_t seed = 0;  // for the pose noise

  static DomeConfig full_bin();  // 88 views, 45-90 degrees, 6 rings
  static DomeConfig low_bin();   // 42 views, 65-90 degrees, 5 rings
  void validate() const;
};

struct DomeView {
  std::string name;               // view_<i> in sweep order
  Pose T_world_camera;            // the true pose the images are rendered from (left camera)
  Pose T_world_camera_recorded;   // the pose written to the data (with calibration noise)
  double elevation_deg = 0.0;
  double azimuth_deg = 0.0;
  double distance_mm = 0.0;
  bool top_centre = false;
};

// All views of the dome in sweep order; view 0 is the top-centre view.
std::vector<DomeView> make_dome(const DomeConfig& config);

// `count` views spread evenly over the sweep (keeping the top-centre view), renamed view_0.. in
// order. Throws binfuse::Error for count < 1; count >= views.size() returns all views.
std::vector<DomeView> select_views(const std::vector<DomeView>& views, int count);

}  // namespace binfuse::sim
