// The built-in analytic bin (AnalyticScene::demo_bin: spheres and boxes in an open bin) as a
// ROBI-layout scene <root>/Analytic/Scene_1 with exact sprayed depth (GT_Depth_Raw) and noisy raw
// depth with outliers (`binfuse analytic-scene`): the demo's data before the simulator, and a
// fixture with exact truth for the fusion tests.
#pragma once

#include <cstddef>
#include <filesystem>

#include "binfuse/core/image.h"
#include "binfuse/core/stereo_rig.h"

namespace binfuse::io {

struct AnalyticSceneConfig {
  int views = 12;                  // dome views (dome_poses, elevations 45..90 degrees)
  double scale = 0.5;              // image scale of the Ensenso rig, (0, 1]
  double noise_mm = 0.15;          // depth noise std at 450 mm; grows with z^2 as for stereo
  double outlier_fraction = 0.01;  // share of pixels replaced by a wrong depth
  double outlier_range_mm = 20.0;  // outliers lie uniformly within +- this of the true depth
  double distance_mm = 450.0;      // camera distance to the bin centre
  unsigned long long seed = 1;
  bool overwrite = false;          // replace an existing scene

  // Throws binfuse::Error naming the field (views, scale, noise_mm, outlier_fraction,
  // outlier_range_mm, distance_mm).
  void validate() const;
};

// The raw depth of view `view`: every valid pixel of `exact_mm` becomes, with probability
// outlier_fraction, a depth uniform within +- outlier_range_mm of the truth, else the truth plus
// Gaussian noise of std noise_mm (z / 450 mm)^2. Deterministic for (seed, view).
DepthImage analytic_raw_depth(const DepthImage& exact_mm, const AnalyticSceneConfig& config, size_t view);

struct AnalyticSceneWritten {
  std::filesystem::path scene_dir;
  StereoRig rig;
  size_t views = 0;
};

// Validates the config and writes the scene (cameras, objects, views with raw and sprayed depth).
AnalyticSceneWritten write_analytic_scene(const std::filesystem::path& dataset_root, const AnalyticSceneConfig& config);

}  // namespace binfuse::io
