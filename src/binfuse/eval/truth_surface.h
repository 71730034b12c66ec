// The ground truth of the reconstruction evaluation (SPEC §9):
//  - simulated scenes (they have Sim/scene.json): the exact scene meshes, the object model at every
//    GT_world2obj pose (label k = Object_k) plus the bin (label 0, Sim/bin.stl);
//  - real ROBI scenes: the mesh that TSDF fusion of GT_Depth_Raw gives, as the paper does; its
//    triangles are labelled with the nearest object (model at its GT pose) when the object model is
//    there and within `object_band_mm`, else 0 (bin / background).
// The ground-truth side of the metrics is the object surface that the sensor can measure in at least
// one of the evaluated views (left camera, right camera and projector; TruthConfig::visibility),
// sampled uniformly (default 0.25 mm spacing).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "binfuse/eval/closest_point.h"
#include "binfuse/io/robi.h"

namespace binfuse::eval {

// Which eyes of the sensor must see a truth sample in one view for it to count as observed.
enum class TruthVisibility {
  left,    // the left camera only (the rule before issue 13; kept so that it can be compared)
  sensor,  // left camera, right camera and projector in the same view: what active stereo measures
};
const char* to_string(TruthVisibility);
// "left" or "sensor"; throws binfuse::Error naming `where` otherwise.
TruthVisibility truth_visibility_from_string(const std::string& name, const std::string& where);

struct TruthConfig {
  double sample_spacing_mm = 0.25;  // one sample per spacing^2 of object surface (SPEC §9)
  // A sample is seen in a view when a pixel of the 3x3 neighbourhood of its projection shows the
  // same object (Sim/Mask) at a depth (Sim/Exact_Depth) within this tolerance plus one pixel
  // footprint (depth / fx) of the sample's depth.
  double seen_tolerance_mm = 0.5;
  // Which eyes must see a sample in one view. left: the pixel test above (the old rule). sensor
  // (default, SPEC §9): the pixel test and, in the same view, one exact test for the left camera,
  // the right camera and the projector: an occlusion ray from the sample (offset by ray_offset_mm
  // along its normal, turned to the left camera) to the eye's centre against the true meshes
  // (objects and bin; the table lies below the bin floor and cannot cut a ray from a part to an
  // eye above it), the sample in front of the eye, inside the camera's image, and on the side of
  // the surface facing the left camera. Poses: the right camera from the view's right-image
  // cam_pose relative to the left one, else the rig's baseline along x; the projector from
  // Sim/scene.json "T_left_projector" (4x4 row-major, mm), else the simulator's convention (half
  // the baseline along the left camera's x axis: the Ensenso's projector sits between its
  // cameras). Both are applied to the left camera's true pose. Simulated scenes only: the real
  // truth (TSDF of GT_Depth_Raw) was scanned through the sensor already.
  TruthVisibility visibility = TruthVisibility::sensor;
  double ray_offset_mm = 0.01;      // the simulator's shadow rays start 0.01 mm off the surface too
  uint64_t seed = 1;                // sample positions are deterministic for a seed
  // Real ROBI truth: TSDF of GT_Depth_Raw.
  double gt_voxel_size_mm = 0.5;
  double gt_truncation_mm = 2.0;
  double object_band_mm = 3.0;      // a GT-mesh triangle within this of an object model is that object's
  void validate() const;
};

struct TruthSurface {
  std::string source;  // "simulation (exact meshes; seen by ...)" or "TSDF of GT_Depth_Raw"
  std::unique_ptr<ClosestPointSurface> surface;  // labels: 0 bin / background, k = Object_k
  std::vector<Eigen::Vector3f> samples;          // object surface seen in >= 1 view, world mm
  std::vector<int32_t> sample_labels;            // object of each sample
  size_t samples_drawn = 0;                      // before the seen-in-a-view filter
  // Simulated scenes: drawn samples the left camera sees in >= 1 view (the count of the old rule,
  // whatever `visibility` is; equal to samples.size() under TruthVisibility::left).
  size_t samples_seen_left = 0;
  // Sensor rule, for diagnosis: drawn samples that in some view also pass the left camera's exact
  // ray (samples_seen_left_exact), and then the projector's too (samples_lit); 0 under the left rule.
  size_t samples_seen_left_exact = 0, samples_lit = 0;
  TruthVisibility visibility = TruthVisibility::sensor;  // the rule `samples` were kept by
  std::string sensor_poses_source;               // where the right camera and projector poses came from
  std::vector<std::string> views;                // views whose visibility counted
  // Bounding-box diagonal of the object surfaces, mm (for the units check).
  double object_extent_mm = 0.0;
};

// The most truth samples one evaluation may draw: about 2 GB with the visibility test's
// per-sample state (point, label, normal, flags). The default 0.25 mm spacing draws 16 per mm^2 of
// object surface, so this allows 3 m^2, far more than a bin of parts.
constexpr size_t kMaxTruthSamples = 50'000'000;

// Uniform samples of the triangles whose label is > 0: each triangle gets floor(area / s^2 + u)
// samples (u uniform in [0,1) from the seed), at uniform barycentric positions. Deterministic.
// `sample_normals`, when given, receives each sample's unit face normal (as the triangle winds).
// Throws binfuse::Error naming sample_spacing_mm, before allocating anything, when the labelled
// area would need more than kMaxTruthSamples samples at this spacing (docs/reliability.md F6).
void sample_surface(const Mesh& mesh, const std::vector<int32_t>& labels, double spacing_mm, uint64_t seed,
                    std::vector<Eigen::Vector3f>& samples, std::vector<int32_t>& sample_labels,
                    std::vector<Eigen::Vector3f>* sample_normals = nullptr);

// The exact meshes of a simulated scene: the object model at every GT_world2obj pose (labels[t] = k
// for Object_k) and the bin (Sim/bin.stl, label 0). Throws binfuse::Error naming the file when the
// poses or the object model are missing.
Mesh simulated_scene_mesh(const io::RobiScene& scene, std::vector<int32_t>& labels);

// Where the other two eyes of the sensor are in each view of a simulated scene (see
// TruthConfig::visibility for the rules): T_left_right per view, T_left_projector, and which
// sources gave them. `sim` is the scene's Sim/scene.json.
struct SensorPoses {
  std::vector<Pose> T_left_right;  // per scene view
  Pose T_left_projector = Pose::Identity();
  std::string source;
};
SensorPoses sensor_poses(const io::RobiScene& scene, const nlohmann::json& sim);

// True when the scene folder has the simulator's extras (Sim/scene.json).
bool is_simulated_scene(const io::RobiScene& scene);

// The ground truth of a scene for the given views (indices into scene.views). Simulated scenes
// use the exact meshes, real ones the TSDF of GT_Depth_Raw. Throws binfuse::Error naming the scene
// when it has neither (no Sim/ and no GT_Depth_Raw), or the object model is missing.
TruthSurface load_truth(const io::RobiScene& scene, const std::vector<size_t>& views, const TruthConfig& = {});

}  // namespace binfuse::eval
