// The ground truth of the reconstruction evaluation (SPEC §9):
//  - simulated scenes (they have Sim/scene.json): the exact scene meshes, the object model at every
//    GT_world2obj pose (label k = Object_k) plus the bin (label 0, Sim/bin.stl);
//  - real ROBI scenes: the mesh that TSDF fusion of GT_Depth_Raw gives, as the paper does; its
//    triangles are labelled with the nearest object (model at its GT pose) when the object model is
//    there and within `object_band_mm`, else 0 (bin / background).
// The ground-truth side of the metrics is the object surface seen in at least one of the evaluated
// views, sampled uniformly (default 0.25 mm spacing).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "binfuse/eval/closest_point.h"
#include "binfuse/io/robi.h"

namespace binfuse::eval {

struct TruthConfig {
  double sample_spacing_mm = 0.25;  // one sample per spacing^2 of object surface (SPEC §9)
  // A sample is seen in a view when a pixel of the 3x3 neighbourhood of its projection shows the
  // same object (Sim/Mask) at a depth (Sim/Exact_Depth) within this tolerance plus one pixel
  // footprint (depth / fx) of the sample's depth.
  double seen_tolerance_mm = 0.5;
  uint64_t seed = 1;                // sample positions are deterministic for a seed
  // Real ROBI truth: TSDF of GT_Depth_Raw.
  double gt_voxel_size_mm = 0.5;
  double gt_truncation_mm = 2.0;
  double object_band_mm = 3.0;      // a GT-mesh triangle within this of an object model is that object's
  void validate() const;
};

struct TruthSurface {
  std::string source;  // "simulation (exact meshes)" or "TSDF of GT_Depth_Raw"
  std::unique_ptr<ClosestPointSurface> surface;  // labels: 0 bin / background, k = Object_k
  std::vector<Eigen::Vector3f> samples;          // object surface seen in >= 1 view, world mm
  std::vector<int32_t> sample_labels;            // object of each sample
  size_t samples_drawn = 0;                      // before the seen-in-a-view filter
  std::vector<std::string> views;                // views whose visibility counted
  // Bounding-box diagonal of the object surfaces, mm (for the units check).
  double object_extent_mm = 0.0;
};

// Uniform samples of the triangles whose label is > 0: each triangle gets floor(area / s^2 + u)
// samples (u uniform in [0,1) from the seed), at uniform barycentric positions. Deterministic.
void sample_surface(const Mesh& mesh, const std::vector<int32_t>& labels, double spacing_mm, uint64_t seed,
                    std::vector<Eigen::Vector3f>& samples, std::vector<int32_t>& sample_labels);

// True when the scene folder has the simulator's extras (Sim/scene.json).
bool is_simulated_scene(const io::RobiScene& scene);

// The ground truth of a scene for the given views (indices into scene.views). Simulated scenes
// use the exact meshes, real ones the TSDF of GT_Depth_Raw. Throws binfuse::Error naming the scene
// when it has neither (no Sim/ and no GT_Depth_Raw), or the object model is missing.
TruthSurface load_truth(const io::RobiScene& scene, const std::vector<size_t>& views, const TruthConfig& = {});

}  // namespace binfuse::eval
