#include "binfuse/fusion/fuse_views.h"

#include <algorithm>

namespace binfuse::fusion {

FuseViewsSummary fuse_views(SceneFusion& fusion, const std::vector<size_t>& views, const FuseViewsOptions& options) {
  FuseViewsSummary s;
  // Hints (SceneFusion::prefetch): the first two views at the start, then after each view the one
  // two ahead, so that the next view is being read while one is integrated.
  for (size_t k = 0; k < std::min<size_t>(2, views.size()); ++k) fusion.prefetch(views[k]);
  for (size_t k = 0; k < views.size(); ++k) {
    const auto [name, valid_pixels] = fusion.integrate(views[k]);
    if (k + 2 < views.size()) fusion.prefetch(views[k + 2]);
    ++s.views;
    if (valid_pixels == 0) ++s.empty_views;
    s.valid_pixels += valid_pixels;
    s.names.push_back(name);
    if (options.progress) options.progress(k + 1, views.size(), name);
    const size_t done = k + 1;
    if (done < views.size() && std::find(options.snapshots.begin(), options.snapshots.end(), done) != options.snapshots.end()) {
      s.snapshot_views.push_back(done);
      if (options.snapshot) options.snapshot(done, fusion.extract_mesh());
    }
  }
  return s;
}

}  // namespace binfuse::fusion
