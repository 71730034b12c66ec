// The view loop of `binfuse fuse` (SPEC §6-§8): integrate the chosen views of a scene into a
// SceneFusion one after another, count the views without valid depth and mesh the volume after
// the asked view counts (snapshots). The caller owns the fusion, so it can resume a loaded volume,
// mesh it afterwards and save it.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/scene_fusion.h"

namespace binfuse::fusion {

struct FuseViewsOptions {
  // View counts after which the volume is meshed (e.g. {10, 30}); counts of 0 or >= the number of
  // views give no snapshot (the final mesh is the caller's extract_mesh()). Any order, repeats allowed.
  std::vector<size_t> snapshots;
  // Called after every view with (views done, views in all, the view's name).
  std::function<void(size_t, size_t, const std::string&)> progress;
  // Called with (view count, mesh) for every snapshot, in fusion order.
  std::function<void(size_t, const Mesh&)> snapshot;
};

struct FuseViewsSummary {
  size_t views = 0;                    // views integrated
  size_t empty_views = 0;              // of them, views with no valid depth pixel
  size_t valid_pixels = 0;             // valid depth pixels over all views
  std::vector<std::string> names;      // the views' names, in fusion order
  std::vector<size_t> snapshot_views;  // the view counts a snapshot was meshed at, in order
};

// Integrates input views `views` (indices into the fusion's input, in this order) with
// fusion.integrate(view). Errors of the fusion (a view that does not load) pass through.
FuseViewsSummary fuse_views(SceneFusion& fusion, const std::vector<size_t>& views, const FuseViewsOptions& options = {});

}  // namespace binfuse::fusion
