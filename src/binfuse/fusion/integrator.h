// Projective integration engine (SPEC §6 / §7): one depth image with its camera and pose is fused
// into a SparseGrid. The engine allocates the blocks that the image's truncation band reaches,
// computes the projective signed distance F = Z(u) - z_v of every voxel in those blocks, and hands
// F to an update policy. TSDF and PSDF differ only in the policy (a small functor), so a third
// fusion model never touches this file.
//
// An UpdatePolicy has
//   using Voxel = ...;
//   void update(Voxel& voxel, float sdf_mm, size_t pixel_index) const;
// where sdf_mm is F clamped to [-t, t] (voxels with F < -t are skipped) and pixel_index is
// row * width + column of the depth pixel the voxel projects to (so per-pixel sigma and inlier
// probability maps ride along with the policy). A policy may also have
//   void update_batch(Voxel* block, const uint32_t* local, const float* sdf_mm,
//                     const uint32_t* pixel_index, size_t n) const;
// equivalent to n update() calls on block[local[i]] (distinct voxels of one block); the engine
// then hands it each block's updates at once (PsdfPolicy vectorises its arithmetic that way).
//
// Determinism: every voxel is updated by exactly one task and blocks are allocated in sorted key
// order, so the grid is bit-identical for any thread count.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "binfuse/core/camera.h"
#include "binfuse/core/error.h"
#include "binfuse/core/image.h"
#include "binfuse/core/pose.h"
#include "binfuse/fusion/incidence.h"
#include "binfuse/fusion/sparse_grid.h"

namespace binfuse::fusion {

struct IntegrationConfig {
  double truncation_mm = 1.5;  // t of SPEC §6 (the paper's 1.5 mm = 3 voxels of 0.5 mm)
  double depth_min_mm = 0.0;   // depths outside [depth_min_mm, depth_max_mm] are ignored
  double depth_max_mm = std::numeric_limits<double>::infinity();
  // projective: F = Z(u) - z_v (SPEC §6, the paper's); incidence: F cos(theta) with the depth
  // map's normals (incidence.h), an estimate of the Euclidean distance that views agree on;
  // incidence_projective_band: F cos(theta), with voxels skipped where F itself is below -t.
  SdfDistance distance = SdfDistance::projective;
  double max_incidence_deg = 75.0;  // incidence distances: cos(theta) is clamped at cos of this

  void validate() const;
};

struct IntegrationStats {
  size_t valid_pixels = 0;       // pixels with a usable depth
  size_t touched_blocks = 0;     // blocks the truncation band reached in this image
  size_t allocated_blocks = 0;   // of those, newly allocated
  size_t updated_voxels = 0;     // voxels whose policy update ran
  bool skipped_over_budget = false;  // GridConfig::skip_views_over_budget left this view out
  // The keys (pack_block_index) of those blocks, sorted: what a caller that keeps a summary per
  // block (nbv::UtilityGrid::refresh) must look at again, without tracing the rays a second time.
  std::vector<uint64_t> touched_block_keys;
};

namespace detail {

// The memory budget (GridConfig::max_memory_mb): true when the view's new blocks fit. Otherwise
// throws binfuse::Error naming the voxel size and what the volume would need, or, with
// skip_views_over_budget, logs a warning and returns false.
bool budget_exceeded(double needed_mb, double budget_mb, double voxel_size_mm, size_t blocks, size_t new_blocks,
                     size_t block_bytes, bool skip);

template <typename Voxel>
bool within_budget(const SparseGrid<Voxel>& grid, const std::vector<uint64_t>& keys) {
  size_t fresh = 0;
  for (uint64_t k : keys) fresh += grid.find_slot(unpack_block_index(k)) == BlockHashMap::kNotFound ? 1u : 0u;
  const double needed_mb =
      static_cast<double>(grid.memory_bytes() + fresh * grid.block_bytes()) / (1024.0 * 1024.0);
  if (needed_mb <= grid.config().max_memory_mb) return true;
  return !budget_exceeded(needed_mb, grid.config().max_memory_mb, grid.config().voxel_size_mm, grid.num_blocks(),
                          fresh, grid.block_bytes(), grid.config().skip_views_over_budget);
}

// Collects the keys of all blocks crossed by the segments [Z - t, Z + t] of the pixel rays
// (Amanatides-Woo traversal in block units). Returns sorted unique keys and counts valid pixels.
std::vector<uint64_t> touched_block_keys(const DepthImage& depth_mm, const Camera& camera,
                                         const Pose& T_world_camera, const IntegrationConfig& config,
                                         double block_size_mm, size_t& valid_pixels);

void validate_frame(const DepthImage& depth_mm, const Camera& camera, const Pose& T_world_camera);

}  // namespace detail

template <typename Policy>
IntegrationStats integrate(SparseGrid<typename Policy::Voxel>& grid, const DepthImage& depth_mm,
                           const Camera& camera, const Pose& T_world_camera,
                           const IntegrationConfig& config, const Policy& policy) {
  config.validate();
  validate_max_incidence(config.max_incidence_deg);
  detail::validate_frame(depth_mm, camera, T_world_camera);
  const FloatImage cosine = config.distance != SdfDistance::projective
                                ? incidence_cosine(depth_mm, camera, config.max_incidence_deg)
                                : FloatImage();
  const float* scale = cosine.empty() ? nullptr : cosine.ptr<float>(0);
  const bool band_on_projective = config.distance == SdfDistance::incidence_projective_band;
  IntegrationStats stats;
  const int bs = grid.block_size();
  const float vs = grid.voxel_size();
  std::vector<uint64_t> keys = detail::touched_block_keys(
      depth_mm, camera, T_world_camera, config, static_cast<double>(vs) * bs, stats.valid_pixels);
  stats.touched_blocks = keys.size();
  if (grid.config().max_memory_mb > 0.0 && !detail::within_budget(grid, keys)) {
    stats.skipped_over_budget = true;
    return stats;
  }

  const size_t blocks_before = grid.num_blocks();
  const std::vector<uint32_t> slots = grid.allocate_blocks(keys);
  stats.allocated_blocks = grid.num_blocks() - blocks_before;

  const Eigen::Isometry3f T_cw = T_world_camera.inverse().cast<float>();
  const Eigen::Matrix3f R = T_cw.linear();
  const Eigen::Vector3f step_x = R.col(0) * vs, step_y = R.col(1) * vs, step_z = R.col(2) * vs;
  const auto fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const auto cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const int width = camera.width, height = camera.height;
  const auto t = static_cast<float>(config.truncation_mm);
  const auto z_min = static_cast<float>(config.depth_min_mm);
  const auto z_max = static_cast<float>(std::min(config.depth_max_mm, 1e30));
  const float* depth = depth_mm.ptr<float>(0);
  const size_t depth_stride = depth_mm.step1();
#if defined(__SSE2__)
  const __m128 fx4 = _mm_set1_ps(fx), fy4 = _mm_set1_ps(fy), cx4 = _mm_set1_ps(cx), cy4 = _mm_set1_ps(cy);
  const __m128 low4 = _mm_set1_ps(-0.5f);
  const __m128 u_end4 = _mm_set1_ps(static_cast<float>(width) - 0.5f), v_end4 = _mm_set1_ps(static_cast<float>(height) - 0.5f);
#endif

  // A policy with update_batch (PSDF) gets each block's voxel updates as one list: the projection
  // loop only collects (voxel, F, pixel), and the policy runs its arithmetic over the list in a
  // form the compiler vectorises. Others (TSDF, two flops per voxel) update in place.
  constexpr bool kBatched = requires(const Policy& p, typename Policy::Voxel* v, const uint32_t* u, const float* f) {
    p.update_batch(v, u, f, u, size_t{0});
  };
  struct Batch {
    std::vector<uint32_t> local, pixel;
    std::vector<float> sdf;
  };
  const size_t block_voxels = static_cast<size_t>(bs) * static_cast<size_t>(bs) * static_cast<size_t>(bs);
  tbb::enumerable_thread_specific<Batch> batches([block_voxels] {
    Batch b;
    if constexpr (kBatched) b.local.resize(block_voxels), b.pixel.resize(block_voxels), b.sdf.resize(block_voxels);
    return b;
  });
  tbb::enumerable_thread_specific<size_t> updated(0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, slots.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    size_t& count = updated.local();
    [[maybe_unused]] Batch& batch = batches.local();
    for (size_t i = r.begin(); i != r.end(); ++i) {
      [[maybe_unused]] size_t queued = 0;
      typename Policy::Voxel* voxels = grid.block(slots[i]);
      const BlockIndex b = grid.block_indices()[slots[i]];
      const Eigen::Vector3f origin = grid.voxel_centre(b * bs);
      const Eigen::Vector3f p0 = T_cw * origin;
      // The voxel `local` at camera depth pz that projects to (u, v), inside the image.
      auto visit = [&](size_t local, float pz, float u, float v) {
        const auto ui = static_cast<int>(u + 0.5f);
        const auto vi = static_cast<int>(v + 0.5f);
        const float zd = depth[static_cast<size_t>(vi) * depth_stride + static_cast<size_t>(ui)];
        if (!(zd > z_min && zd <= z_max)) return;  // invalid (0, NaN) or out of range
        const size_t pixel = static_cast<size_t>(vi) * static_cast<size_t>(width) + static_cast<size_t>(ui);
        float sdf = zd - pz;
        if (scale != nullptr) {
          if (band_on_projective && sdf < -t) return;
          sdf *= scale[pixel];
        }
        if (sdf < -t) return;
        if (sdf > t) sdf = t;
        if constexpr (kBatched) {
          // The policy reads this voxel only after the block's projections: fetch it meanwhile
          // (the update loop otherwise waits on memory for most voxels).
          __builtin_prefetch(voxels + local, 1);
          batch.local[queued] = static_cast<uint32_t>(local);
          batch.pixel[queued] = static_cast<uint32_t>(pixel);
          batch.sdf[queued] = sdf;
          ++queued;
        } else {
          policy.update(voxels[local], sdf, pixel);
        }
        ++count;
      };
      size_t local = 0;
      for (int z = 0; z < bs; ++z) {
        for (int y = 0; y < bs; ++y) {
          Eigen::Vector3f p = p0 + step_y * static_cast<float>(y) + step_z * static_cast<float>(z);
#if defined(__SSE2__)
          if (bs % 4 == 0) {
            // Four voxels at a time: the same points (the running sum p += step_x) and the same
            // float operations as the scalar loop below, one division for four projections.
            for (int x0 = 0; x0 < bs; x0 += 4, local += 4) {
              alignas(16) float px[4], py[4], pz[4], pu[4], pv[4];
              for (size_t k = 0; k < 4; ++k, p += step_x) px[k] = p.x(), py[k] = p.y(), pz[k] = p.z();
              const __m128 z4 = _mm_load_ps(pz);
              const __m128 inv_z = _mm_div_ps(_mm_set1_ps(1.0f), z4);
              const __m128 u = _mm_add_ps(_mm_mul_ps(_mm_mul_ps(fx4, _mm_load_ps(px)), inv_z), cx4);
              const __m128 v = _mm_add_ps(_mm_mul_ps(_mm_mul_ps(fy4, _mm_load_ps(py)), inv_z), cy4);
              // In front of the camera and on the image (false for NaN, as below).
              const __m128 inside = _mm_and_ps(
                  _mm_and_ps(_mm_cmpgt_ps(z4, _mm_setzero_ps()), _mm_and_ps(_mm_cmpge_ps(u, low4), _mm_cmpge_ps(v, low4))),
                  _mm_and_ps(_mm_cmplt_ps(u, u_end4), _mm_cmplt_ps(v, v_end4)));
              const int mask = _mm_movemask_ps(inside);
              if (mask == 0) continue;
              _mm_store_ps(pu, u);
              _mm_store_ps(pv, v);
              for (size_t k = 0; k < 4; ++k)
                if ((mask >> k) & 1) visit(local + k, pz[k], pu[k], pv[k]);
            }
            continue;
          }
#endif
          for (int x = 0; x < bs; ++x, ++local, p += step_x) {
            const float pz = p.z();
            if (pz <= 0.0f) continue;
            const float inv_z = 1.0f / pz;
            const float u = fx * p.x() * inv_z + cx;
            const float v = fy * p.y() * inv_z + cy;
            // Nearest pixel; the bounds test also rejects NaN.
            if (!(u >= -0.5f && v >= -0.5f && u < static_cast<float>(width) - 0.5f &&
                  v < static_cast<float>(height) - 0.5f))
              continue;
            visit(local, pz, u, v);
          }
        }
      }
      if constexpr (kBatched) policy.update_batch(voxels, batch.local.data(), batch.sdf.data(), batch.pixel.data(), queued);
    }
  });
  for (size_t c : updated) stats.updated_voxels += c;
  stats.touched_block_keys = std::move(keys);
  return stats;
}

}  // namespace binfuse::fusion
