#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {

size_t remove_voxels_below_weight(SparseGrid<TsdfVoxel>& grid, float threshold) {
  size_t removed = 0;
  for (size_t s = 0; s < grid.num_blocks(); ++s) {
    TsdfVoxel* voxels = grid.block(s);
    for (size_t i = 0; i < grid.voxels_per_block(); ++i) {
      if (voxels[i].weight > 0.0f && voxels[i].weight < threshold) {
        voxels[i] = TsdfVoxel{};
        ++removed;
      }
    }
  }
  return removed;
}

}  // namespace binfuse::fusion
