#include "binfuse/io/depth_range.h"

#include <algorithm>

namespace binfuse::io {

void DepthRange::add(const DepthImage& depth_mm) {
  for (int v = 0; v < depth_mm.rows; ++v)
    for (int u = 0; u < depth_mm.cols; ++u) {
      const float z = depth_mm(v, u);
      ++total;
      if (!is_valid_depth(z)) continue;
      ++valid;
      min_mm = std::min(min_mm, double(z));
      max_mm = std::max(max_mm, double(z));
    }
}

double DepthRange::valid_percent() const { return total == 0 ? 0.0 : 100.0 * double(valid) / double(total); }

DepthRange depth_range(const DepthSequence& sequence) {
  DepthRange range;
  for (size_t i = 0; i < sequence.size(); ++i) range.add(sequence.load(i).depth_mm);
  return range;
}

RobiSceneSummary summarize_robi_scene(const RobiScene& scene) {
  RobiSceneSummary s;
  for (size_t i = 0; i < scene.views.size(); ++i) {
    s.pattern_pairs += scene.views[i].has_pattern;
    s.stereo_pairs += scene.views[i].has_stereo;
    s.gt_depth_views += scene.views[i].has_gt_depth;
    s.raw.add(scene.load_depth(i));
    if (scene.views[i].has_gt_depth) s.sprayed.add(scene.load_gt_depth(i));
  }
  return s;
}

}  // namespace binfuse::io
