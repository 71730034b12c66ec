#include "binfuse/fusion/integrator.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>

namespace binfuse::fusion {

void IntegrationConfig::validate() const {
  require(std::isfinite(truncation_mm) && truncation_mm > 0.0,
          "truncation must be a positive number of millimetres, got " + std::to_string(truncation_mm),
          "truncation_mm", "use about 3 voxel sizes, e.g. 1.5 for 0.5 mm voxels");
  require(!std::isnan(depth_min_mm) && !std::isnan(depth_max_mm) && depth_min_mm >= 0.0 &&
              depth_max_mm > depth_min_mm,
          fmt::format("the depth range must satisfy 0 <= minimum < maximum (it is {} to {} mm)", depth_min_mm, depth_max_mm),
          "depth_min_mm / depth_max_mm",
          "leave them at their defaults (0, infinity) or give a valid range");
}

namespace detail {

bool budget_exceeded(double needed_mb, double budget_mb, double voxel_size_mm, size_t blocks, size_t new_blocks,
                     size_t block_bytes, bool skip) {
  const std::string what = fmt::format(
      "fusing this view would take the volume to {:.1f} MB ({} + {} new blocks of {} bytes at {} mm voxels), over the "
      "memory budget of {:.1f} MB",
      needed_mb, blocks, new_blocks, block_bytes, voxel_size_mm, budget_mb);
  if (skip) {
    spdlog::warn("{}: view left out (views over the budget are skipped)", what);
    return true;
  }
  throw Error(what, "max_memory_mb",
              "use a larger voxel_size_mm (a surface's memory grows with 1 / voxel^2), raise max_memory_mb, or fuse "
              "fewer views");
}

void validate_frame(const DepthImage& depth_mm, const Camera& camera, const Pose& T_world_camera) {
  camera.validate("camera of the depth image");
  require(!depth_mm.empty(), "depth image is empty", "depth image",
          "give a depth image with the camera's size");
  require(depth_mm.cols == camera.width && depth_mm.rows == camera.height,
          "depth image is " + std::to_string(depth_mm.cols) + "x" + std::to_string(depth_mm.rows) +
              " but the camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height),
          "depth image", "use the camera file that belongs to these images (or rescale them)");
  require(is_rigid(T_world_camera.matrix()), "camera pose is not rigid", "T_world_camera",
          "give an orthonormal rotation with det +1 and last row 0 0 0 1");
}

namespace {

// Neighbouring pixels touch the same few blocks; a small direct-mapped cache of recently seen
// keys drops most repeats before they reach the list that is sorted at the end.
struct RecentKeys {
  static constexpr size_t kSize = 512;
  std::array<uint64_t, kSize> keys;
  RecentKeys() { keys.fill(~uint64_t{0}); }
  // True when key was not in the cache (and records it).
  bool insert(uint64_t key) {
    uint64_t& slot = keys[(key * 0x9E3779B97F4A7C15ULL) >> 55];
    if (slot == key) return false;
    slot = key;
    return true;
  }
};

// Appends the keys of the blocks crossed by segment a -> b (block units) to out.
void traverse_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, RecentKeys& recent,
                      std::vector<uint64_t>& out) {
  Eigen::Vector3i cell(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())),
                       static_cast<int>(std::floor(a.z())));
  const Eigen::Vector3i last(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())),
                             static_cast<int>(std::floor(b.z())));
  const Eigen::Vector3d d = b - a;
  std::array<int, 3> step{};
  std::array<double, 3> t_max{}, t_delta{};
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) {
      step[static_cast<size_t>(i)] = 1;
      t_delta[static_cast<size_t>(i)] = 1.0 / d[i];
      t_max[static_cast<size_t>(i)] = (std::floor(a[i]) + 1.0 - a[i]) / d[i];
    } else if (d[i] < 0) {
      step[static_cast<size_t>(i)] = -1;
      t_delta[static_cast<size_t>(i)] = -1.0 / d[i];
      t_max[static_cast<size_t>(i)] = (a[i] - std::floor(a[i])) / -d[i];
    } else {
      t_delta[static_cast<size_t>(i)] = std::numeric_limits<double>::infinity();
      t_max[static_cast<size_t>(i)] = std::numeric_limits<double>::infinity();
    }
  }
  auto push = [&out, &recent](const Eigen::Vector3i& c) {
    const uint64_t key = pack_block_index(c);
    if (recent.insert(key)) out.push_back(key);
  };
  push(cell);
  // A segment of length L crosses at most 3 * (ceil(L) + 1) cells: bound the loop against
  // pathological floating-point input.
  const int max_steps = 3 * (static_cast<int>(d.cwiseAbs().sum()) + 2);
  for (int n = 0; n < max_steps && cell != last; ++n) {
    size_t axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > 1.0) break;
    cell[static_cast<int>(axis)] += step[axis];
    t_max[axis] += t_delta[axis];
    push(cell);
  }
}

// Drops repeats of the key just emitted before the hash cache (neighbouring pixels mostly give
// the same blocks in the same order).
struct KeySink {
  RecentKeys recent;
  std::vector<uint64_t> keys;
  uint64_t last = ~uint64_t{0};
  // End cells of the last segment whose cells are known from them alone (equal, or one axis
  // apart): a next segment with the same end cells crosses the same cells.
  Eigen::Vector3i last_a{0, 0, 0}, last_b{0, 0, 0};
  bool has_last_ends = false;
  void push(const Eigen::Vector3i& cell) {
    const uint64_t key = pack_block_index(cell);
    if (key == last) return;
    last = key;
    if (recent.insert(key)) keys.push_back(key);
  }
};

// floor(x) for |x| < 2^31 (the callers keep points within the block coordinate limit): a
// truncation and one compare, where std::floor on x86-64's baseline SSE2 is a longer sequence.
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - static_cast<int>(x < static_cast<double>(i));
}

inline Eigen::Vector3i floor_cell(const Eigen::Vector3d& p) {
  return {floor_int(p.x()), floor_int(p.y()), floor_int(p.z())};
}

// The blocks crossed by segment a -> b (block units), the same set of cells as
// traverse_segment. Most segments of a frame are shorter than a block: their end cells are equal
// (one block) or differ by at most one in each axis, and then the crossed cells are the start
// cell followed by one step per differing axis, in the order of the crossing parameters t that
// Amanatides-Woo computes (ties to the lower axis, as its strict comparisons do). Longer
// segments, and crossings whose t rounds past the end point, take the traversal itself.
void segment_cells(const Eigen::Vector3d& a, const Eigen::Vector3d& b, KeySink& sink) {
  const Eigen::Vector3i ca = floor_cell(a), cb = floor_cell(b);
  if (sink.has_last_ends && ca == sink.last_a && cb == sink.last_b) return;
  sink.has_last_ends = false;
  if (ca == cb) {
    sink.push(ca);
    sink.last_a = ca, sink.last_b = cb, sink.has_last_ends = true;
    return;
  }
  std::array<double, 3> t{};
  std::array<int, 3> axis{};
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const int diff = cb[i] - ca[i];
    if (diff == 0) continue;
    if (diff > 1 || diff < -1) {
      traverse_segment(a, b, sink.recent, sink.keys);
      sink.last = ~uint64_t{0};
      return;
    }
    const double d = b[i] - a[i];
    // The same expressions as traverse_segment's first t_max.
    const double fa = ca[i];  // std::floor(a[i]), exactly
    const double ti = d > 0 ? (fa + 1.0 - a[i]) / d : (a[i] - fa) / -d;
    if (!(d != 0 && ti <= 1.0)) {
      traverse_segment(a, b, sink.recent, sink.keys);
      sink.last = ~uint64_t{0};
      return;
    }
    // Insertion in ascending t; an equal t stays behind the lower axis already there.
    int k = n++;
    while (k > 0 && ti < t[static_cast<size_t>(k - 1)]) {
      t[static_cast<size_t>(k)] = t[static_cast<size_t>(k - 1)];
      axis[static_cast<size_t>(k)] = axis[static_cast<size_t>(k - 1)];
      --k;
    }
    t[static_cast<size_t>(k)] = ti;
    axis[static_cast<size_t>(k)] = i;
  }
  Eigen::Vector3i cell = ca;
  sink.push(cell);
  for (int k = 0; k < n; ++k) {
    const int i = axis[static_cast<size_t>(k)];
    cell[i] = cb[i];
    sink.push(cell);
  }
  // One face crossed: the cells are the two end cells, whatever the crossing's t, so a next
  // segment with these end cells adds nothing. (Two or three faces: the middle cells depend on
  // the order of the crossings.)
  if (n == 1) sink.last_a = ca, sink.last_b = cb, sink.has_last_ends = true;
}

void sort_unique(std::vector<uint64_t>& keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
}

}  // namespace

std::vector<uint64_t> touched_block_keys(const DepthImage& depth_mm, const Camera& camera,
                                         const Pose& T_world_camera, const IntegrationConfig& config,
                                         double block_size_mm, size_t& valid_pixels) {
  const double t = config.truncation_mm;
  const double z_max = std::min(config.depth_max_mm, 1e30);  // also rejects +infinity
  const double inv_block = 1.0 / block_size_mm;
  // Block coordinates must stay within the grid's key range (block_index.h); a point past it
  // would wrap to another block's key.
  const auto limit = static_cast<double>(kBlockCoordinateLimit);
  struct Local {
    KeySink sink;
    size_t valid = 0;
    double too_far_mm = 0.0;  // a depth whose band leaves the key range (0: none)
  };
  tbb::enumerable_thread_specific<Local> locals;
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  // (u - cx) / fx per column, the same value the per-pixel expression gives.
  std::vector<double> ray_x(static_cast<size_t>(depth_mm.cols));
  for (int u = 0; u < depth_mm.cols; ++u) ray_x[static_cast<size_t>(u)] = (u - camera.cx) / camera.fx;
  tbb::parallel_for(tbb::blocked_range<int>(0, depth_mm.rows, 8), [&](const tbb::blocked_range<int>& rows) {
    Local& local = locals.local();
    for (int v = rows.begin(); v != rows.end(); ++v) {
      const float* row = depth_mm.ptr<float>(v);
      const double ray_y = (v - camera.cy) / camera.fy;
      for (int u = 0; u < depth_mm.cols; ++u) {
        const double z = row[u];
        if (!(z > config.depth_min_mm && z <= z_max)) continue;
        ++local.valid;
        // Ray direction scaled so that its camera z component is 1: points at depth z are origin + z * ray.
        const Eigen::Vector3d ray = R * Eigen::Vector3d(ray_x[static_cast<size_t>(u)], ray_y, 1.0);
        const double z_near = std::max(z - t, 1e-3);
        const Eigen::Vector3d a = (origin + z_near * ray) * inv_block;
        const Eigen::Vector3d b = (origin + (z + t) * ray) * inv_block;
        if (!((a.array().abs() < limit).all() && (b.array().abs() < limit).all())) {
          local.too_far_mm = z;
          continue;
        }
        segment_cells(a, b, local.sink);
      }
      // Keep thread-local lists compact on large images.
      if (local.sink.keys.size() > (1u << 20)) sort_unique(local.sink.keys);
    }
  });
  std::vector<uint64_t> keys;
  valid_pixels = 0;
  double too_far_mm = 0.0;
  for (Local& local : locals) {
    keys.insert(keys.end(), local.sink.keys.begin(), local.sink.keys.end());
    valid_pixels += local.valid;
    too_far_mm = std::max(too_far_mm, local.too_far_mm);
  }
  if (too_far_mm > 0.0)
    throw Error(fmt::format("a depth of {:g} mm puts the truncation band beyond the grid's range of +-{} blocks of "
                            "{:g} mm",
                            too_far_mm, kBlockCoordinateLimit, block_size_mm),
                "depth image / depth_max_mm",
                "set depth_max_mm (--depth-max-mm) to the sensor's range so that far readings are ignored, or check "
                "the depth scale");
  sort_unique(keys);
  return keys;
}

}  // namespace detail
}  // namespace binfuse::fusion
