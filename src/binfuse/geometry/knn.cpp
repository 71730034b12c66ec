#include "binfuse/geometry/knn.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "binfuse/core/error.h"
#include "binfuse/core/target_clones.h"

namespace binfuse::geometry {

namespace {

// The one squared-distance formula of the module, so that both searches rank points identically.
inline float squared_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x();
  const float dy = a.y() - b.y();
  const float dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

// Distance from point p to the plane through the camera centre that holds the rays of image column
// (or row) `coordinate`: the plane X - t Z = 0 with t = (coordinate - c) / f, where X is p's x (or
// y) and Z its depth. Returns the absolute distance.
inline double distance_to_ray_plane(double p_lateral, double p_depth, double coordinate, double c,
                                    double f) {
  const double t = (coordinate - c) / f;
  return std::abs(p_lateral - t * p_depth) / std::sqrt(1.0 + t * t);
}

// Relative safety margin of the certificate d_k^2 <= B^2: float points carry about 1e-7 relative
// rounding, so a point on the bounding plane could appear up to that much inside it.
constexpr double kCertificateMargin = 1e-5;

}  // namespace

size_t OrganisedCloud::valid_count() const {
  return static_cast<size_t>(std::count(valid.begin(), valid.end(), uint8_t{1}));
}

OrganisedCloud organised_cloud_from_depth(const DepthImage& depth_mm, const Camera& camera) {
  camera.validate("camera of the depth map");
  require(!depth_mm.empty(), "the depth map is empty", "depth map",
          "pass a depth image with at least one pixel");
  require(depth_mm.cols == camera.width && depth_mm.rows == camera.height,
          "depth map size " + std::to_string(depth_mm.cols) + "x" + std::to_string(depth_mm.rows) +
              " differs from the camera's " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height),
          "depth map", "use the camera (intrinsics) of this depth map, scaled to its size");
  OrganisedCloud cloud;
  cloud.width = depth_mm.cols;
  cloud.height = depth_mm.rows;
  cloud.camera = camera;
  const size_t n = static_cast<size_t>(cloud.width) * static_cast<size_t>(cloud.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(n, Eigen::Vector3f(nan, nan, nan));
  cloud.valid.assign(n, 0);
  for (int y = 0; y < cloud.height; ++y) {
    const float* row = depth_mm[y];
    for (int x = 0; x < cloud.width; ++x) {
      const float z = row[x];
      if (!is_valid_depth(z)) continue;
      const size_t i = cloud.index(x, y);
      cloud.points[i] = camera.backproject(x, y, z).cast<float>();
      cloud.valid[i] = 1;
    }
  }
  return cloud;
}

void WindowKnnConfig::validate(const std::string& where) const {
  require(neighbours >= 1, "the number of neighbours must be >= 1 (got " +
                               std::to_string(neighbours) + ")",
          where + ".neighbours", "use a positive count, e.g. 24");
  require(initial_radius_px >= 1 && max_radius_px >= initial_radius_px && max_radius_px <= 256,
          "the kNN window radii must satisfy 1 <= initial <= largest <= 256 px (got " +
              std::to_string(initial_radius_px) + ", " + std::to_string(max_radius_px) + ")",
          where + ".initial_radius_px / max_radius_px", "use e.g. 3 and 32");
}

double outside_window_distance_bound(const OrganisedCloud& cloud, int x, int y, int x0, int x1,
                                     int y0, int y1) {
  const Eigen::Vector3f& p = cloud.points[cloud.index(x, y)];
  const Camera& cam = cloud.camera;
  double bound = std::numeric_limits<double>::infinity();
  if (x0 > 0) bound = std::min(bound, distance_to_ray_plane(p.x(), p.z(), x0 - 1, cam.cx, cam.fx));
  if (x1 < cloud.width - 1)
    bound = std::min(bound, distance_to_ray_plane(p.x(), p.z(), x1 + 1, cam.cx, cam.fx));
  if (y0 > 0) bound = std::min(bound, distance_to_ray_plane(p.y(), p.z(), y0 - 1, cam.cy, cam.fy));
  if (y1 < cloud.height - 1)
    bound = std::min(bound, distance_to_ray_plane(p.y(), p.z(), y1 + 1, cam.cy, cam.fy));
  return bound;
}

namespace {
// The sign bit is cleared so that every key is below 2^63 and signed 64-bit comparison (which
// AVX2 has, unlike unsigned) ranks keys as unsigned comparison does. Squared distances are +0 or
// positive, so only a NaN's sign changes (NaN can only come from a hand-made cloud with a valid
// non-finite point): NaN distances still rank after every finite one.
inline uint64_t neighbour_key(float sq_distance, size_t index) {
  uint32_t bits;
  std::memcpy(&bits, &sq_distance, sizeof bits);
  return (static_cast<uint64_t>(bits & 0x7fffffffu) << 32) | static_cast<uint64_t>(index);
}
inline Neighbour neighbour_from_key(uint64_t key) {
  const auto bits = static_cast<uint32_t>(key >> 32);
  float d;
  std::memcpy(&d, &bits, sizeof d);
  return {d, static_cast<uint32_t>(key & 0xffffffffu)};
}

#define BINFUSE_KNN_HOT BINFUSE_TARGET_CLONES

// Largest candidate list that rank_select handles (its work grows as count^2).
constexpr size_t kRankSelectMax = 64;

// Moves the k smallest of keys[0, count) (k <= count <= kRankSelectMax) to keys[0, k) in
// ascending order. Keys are distinct (they hold the index), so each key's rank is the number of
// keys below it: count^2 comparisons without a data-dependent branch, which GCC vectorises (AVX2
// clone), and each key is written straight to its place. For the ~10-30 candidates of a typical
// pixel this is several times faster than std::nth_element, whose partition branches mispredict.
BINFUSE_KNN_HOT void rank_select(uint64_t* keys, size_t count, size_t k) {
  // Signed copy (every key is below 2^63), padded to whole vectors with keys that count nothing.
  constexpr size_t kPad = 4;
  int64_t padded[kRankSelectMax + kPad];
  const size_t n = (count + kPad - 1) / kPad * kPad;
  for (size_t j = 0; j < count; ++j) padded[j] = static_cast<int64_t>(keys[j]);
  for (size_t j = count; j < n; ++j) padded[j] = std::numeric_limits<int64_t>::max();
  uint64_t sorted[kRankSelectMax];
  for (size_t i = 0; i < count; ++i) {
    const int64_t key = padded[i];
    int64_t rank = 0;
    for (size_t j = 0; j < n; ++j) rank += static_cast<int64_t>(padded[j] < key);
    sorted[rank] = static_cast<uint64_t>(key);
  }
  std::copy(sorted, sorted + k, keys);
}

// Moves the k smallest of keys[0, count) (k <= count) to keys[0, k), the k-th at keys[k - 1];
// ascending when k <= kRankSelectMax.
void select_k_smallest(uint64_t* keys, size_t count, size_t k) {
  if (count > kRankSelectMax) {
    std::nth_element(keys, keys + (k - 1), keys + count);
    count = k;
    if (k > kRankSelectMax) return;
  }
  rank_select(keys, count, k);
}
}  // namespace

WindowKnnResult window_knn(const OrganisedCloud& cloud, int x, int y,
                           const WindowKnnConfig& config, KnnScratch& scratch,
                           KnnWarmStart warm, bool sorted) {
  const size_t k = static_cast<size_t>(config.neighbours);
  const Eigen::Vector3f p = cloud.points[cloud.index(x, y)];
  // The candidate list lives in scratch.keys, sized once for the largest window plus k so that
  // the scan can write without capacity checks (branch-free: write, then advance when kept).
  const size_t side = 2 * static_cast<size_t>(config.max_radius_px) + 1;
  if (scratch.keys.size() < side * side + k) scratch.keys.resize(side * side + k);
  uint64_t* const keys = scratch.keys.data();
  size_t count = 0;
  // Once k candidates are known, a new one only matters when it beats the current k-th key (the k
  // best can only improve as the window grows), so the list is cut back to k after each step and
  // later candidates are filtered against that threshold.
  uint64_t threshold = std::numeric_limits<uint64_t>::max();
  auto scan_row = [&](int yy, int xa, int xb) {
    const size_t row = cloud.index(0, yy);
    const uint8_t* valid = cloud.valid.data() + row;
    const Eigen::Vector3f* pts = cloud.points.data() + row;
    for (int xx = xa; xx <= xb; ++xx) {
      const auto c = static_cast<size_t>(xx);
      const uint64_t key = neighbour_key(squared_distance(p, pts[c]), row + c);
      keys[count] = key;
      count += static_cast<size_t>(valid[c] != 0 && key < threshold);
    }
  };
  bool threshold_is_kth = false;  // then count == k means nothing was added since the selection
  auto keep_best_k = [&] {
    if (count < k || (count == k && threshold_is_kth)) return;
    threshold_is_kth = true;
    select_k_smallest(keys, count, k);
    count = k;
    threshold = keys[k - 1];
  };
  int radius = std::clamp(warm.radius_px > 0 ? warm.radius_px : config.initial_radius_px, 1,
                          config.max_radius_px);
  // Window [x0, x1] x [y0, y1] already scanned; each growth scans only the new ring, so every
  // pixel is looked at once.
  int x0 = std::max(0, x - radius), x1 = std::min(cloud.width - 1, x + radius);
  int y0 = std::max(0, y - radius), y1 = std::min(cloud.height - 1, y + radius);
  if (warm.kth_sq_distance > 0.0f) {
    // Pre-filter with the guessed d_k (10% slack): valid only when at least k candidates pass
    // (then the k nearest all pass). The candidates are split at 0.9 d_k: when fewer than k lie
    // below it, all of those are among the k nearest, and only the rest (the band up to 1.1 d_k,
    // ~1/3 of the candidates) need ranking, which costs the square of their number.
    threshold = neighbour_key(warm.kth_sq_distance * 1.21f, 0xffffffffu);
    const uint64_t sure_below = neighbour_key(warm.kth_sq_distance * 0.81f, 0);
    if (scratch.band.size() < side * side) scratch.band.resize(side * side);
    uint64_t* const band = scratch.band.data();
    size_t in_band = 0;
    for (int yy = y0; yy <= y1; ++yy) {
      const size_t row = cloud.index(0, yy);
      const uint8_t* valid = cloud.valid.data() + row;
      const Eigen::Vector3f* pts = cloud.points.data() + row;
      for (int xx = x0; xx <= x1; ++xx) {
        const auto c = static_cast<size_t>(xx);
        const uint64_t key = neighbour_key(squared_distance(p, pts[c]), row + c);
        const bool candidate = valid[c] != 0 && key < threshold;
        const bool sure = key < sure_below;
        keys[count] = key;
        count += static_cast<size_t>(candidate && sure);
        band[in_band] = key;
        in_band += static_cast<size_t>(candidate && !sure);
      }
    }
    if (count + in_band < k) {
      count = 0;
      threshold = std::numeric_limits<uint64_t>::max();
    } else if (count < k) {
      const size_t need = k - count;
      select_k_smallest(band, in_band, need);
      std::copy(band, band + need, keys + count);
      count = k;
      threshold = band[need - 1];  // above every sure key
      threshold_is_kth = true;
    }
  }
  if (count == 0)
    for (int yy = y0; yy <= y1; ++yy) scan_row(yy, x0, x1);
  keep_best_k();
  WindowKnnResult result;
  for (;;) {
    const bool full = count >= k;
    const bool whole_image = x0 == 0 && y0 == 0 && x1 == cloud.width - 1 && y1 == cloud.height - 1;
    bool certified = whole_image;
    if (full && !certified) {
      const double bound = outside_window_distance_bound(cloud, x, y, x0, x1, y0, y1);
      certified = neighbour_from_key(threshold).sq_distance <= bound * bound * (1.0 - kCertificateMargin);
    }
    if ((full && certified) || whole_image || radius >= config.max_radius_px) {
      result.radius_px = radius;
      result.status = !full ? KnnStatus::too_few : certified ? KnnStatus::exact : KnnStatus::window_limited;
      if (sorted) std::sort(keys, keys + count);
      scratch.neighbours.resize(count);
      for (size_t j = 0; j < count; ++j) scratch.neighbours[j] = neighbour_from_key(keys[j]);
      result.neighbours = std::span<const Neighbour>(scratch.neighbours.data(), count);
      return result;
    }
    // Grow by one pixel (holes: by doubling while the window holds fewer than k valid pixels).
    radius = std::min(config.max_radius_px, full ? radius + 1 : radius * 2);
    const int nx0 = std::max(0, x - radius), nx1 = std::min(cloud.width - 1, x + radius);
    const int ny0 = std::max(0, y - radius), ny1 = std::min(cloud.height - 1, y + radius);
    for (int yy = ny0; yy < y0; ++yy) scan_row(yy, nx0, nx1);
    for (int yy = y1 + 1; yy <= ny1; ++yy) scan_row(yy, nx0, nx1);
    for (int yy = y0; yy <= y1; ++yy) {
      if (nx0 < x0) scan_row(yy, nx0, x0 - 1);
      if (nx1 > x1) scan_row(yy, x1 + 1, nx1);
    }
    x0 = nx0, x1 = nx1, y0 = ny0, y1 = ny1;
    keep_best_k();
  }
}

// ---- k-d tree --------------------------------------------------------------------------------

namespace {
struct PointAdaptor {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<Eigen::Index>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, PointAdaptor, float, uint32_t>, PointAdaptor, 3, uint32_t>;
}  // namespace

struct KdTree::Impl {
  std::vector<Eigen::Vector3f> points;
  PointAdaptor adaptor;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points) : impl_(std::make_unique<Impl>()) {
  for (size_t i = 0; i < points.size(); ++i)
    require(points[i].allFinite(), "point " + std::to_string(i) + " is not finite",
            "k-d tree input", "remove invalid points (no depth) before building the tree");
  require(points.size() < std::numeric_limits<uint32_t>::max(), "too many points", "k-d tree input",
          "split the cloud");
  impl_->points.assign(points.begin(), points.end());
  impl_->adaptor.points = &impl_->points;
  impl_->tree = std::make_unique<Tree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

size_t KdTree::size() const { return impl_->points.size(); }
const std::vector<Eigen::Vector3f>& KdTree::points() const { return impl_->points; }

void KdTree::knn(const Eigen::Vector3f& query, int k, std::vector<Neighbour>& out) const {
  const size_t want = std::min(static_cast<size_t>(std::max(k, 0)), impl_->points.size());
  out.resize(want);
  if (want == 0) return;
  // nanoflann writes indices and distances into separate arrays; reuse out's memory for both by
  // writing into thread-local buffers sized once.
  thread_local std::vector<uint32_t> indices;
  thread_local std::vector<float> sq;
  indices.resize(want);
  sq.resize(want);
  const size_t found = impl_->tree->knnSearch(query.data(), want, indices.data(), sq.data());
  out.resize(found);
  // Distances are re-evaluated with the module's one formula so both searches rank identically.
  for (size_t i = 0; i < found; ++i)
    out[i] = {squared_distance(query, impl_->points[indices[i]]), indices[i]};
  std::sort(out.begin(), out.end());
}

void KdTree::radius(const Eigen::Vector3f& query, float radius_mm, std::vector<Neighbour>& out) const {
  thread_local std::vector<std::pair<uint32_t, float>> found;
  found.clear();
  // nanoflann's L2 radius is a squared distance.
  impl_->tree->radiusSearch(query.data(), radius_mm * radius_mm, found, nanoflann::SearchParams(32, 0.0f, false));
  out.clear();
  const float r2 = radius_mm * radius_mm;
  for (const auto& [index, d2] : found) {
    const float exact = squared_distance(query, impl_->points[index]);
    if (exact <= r2) out.push_back({exact, index});
  }
  std::sort(out.begin(), out.end());
}

}  // namespace binfuse::geometry
