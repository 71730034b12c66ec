// What the depth maps of a scene or a frame sequence hold (`binfuse info`): the smallest and the
// largest valid depth and the share of valid pixels, and for a ROBI scene the image counts.
#pragma once

#include <cstddef>
#include <limits>

#include "binfuse/core/image.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/robi.h"

namespace binfuse::io {

// Valid depth: is_valid_depth (finite and > 0).
struct DepthRange {
  double min_mm = std::numeric_limits<double>::infinity();  // +inf while no pixel is valid
  double max_mm = 0.0;
  size_t valid = 0, total = 0;  // pixels

  void add(const DepthImage& depth_mm);
  double valid_percent() const;  // 100 valid / total; 0 when there is no pixel
};

// Reads every frame.
DepthRange depth_range(const DepthSequence& sequence);

struct RobiSceneSummary {
  size_t pattern_pairs = 0, stereo_pairs = 0, gt_depth_views = 0;  // views with such images
  DepthRange raw;      // the raw depth of every view
  DepthRange sprayed;  // GT_Depth_Raw of the views that have it
};

// Reads every view's raw depth and GT_Depth_Raw.
RobiSceneSummary summarize_robi_scene(const RobiScene& scene);

}  // namespace binfuse::io
