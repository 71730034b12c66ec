#include "binfuse/geometry/knn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "binfuse/core/error.h"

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
  require(initial_radius_px >= 1 && max_radius_px >= initial_radius_px,
          "window radii must satisfy 1 <= initial_radius_px <= max_radius_px (got " +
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

WindowKnnResult window_knn(const OrganisedCloud& cloud, int x, int y,
                           const WindowKnnConfig& config, KnnScratch& scratch) {
  const size_t k = static_cast<size_t>(config.neighbours);
  const Eigen::Vector3f& p = cloud.points[cloud.index(x, y)];
  std::vector<Neighbour>& cand = scratch.candidates;
  int radius = std::min(config.initial_radius_px, config.max_radius_px);
  WindowKnnResult result;
  for (;;) {
    const int x0 = std::max(0, x - radius), x1 = std::min(cloud.width - 1, x + radius);
    const int y0 = std::max(0, y - radius), y1 = std::min(cloud.height - 1, y + radius);
    cand.clear();  // keeps its capacity: no allocation once the largest window was seen
    for (int yy = y0; yy <= y1; ++yy) {
      const size_t row = cloud.index(0, yy);
      for (int xx = x0; xx <= x1; ++xx) {
        const size_t i = row + static_cast<size_t>(xx);
        if (!cloud.valid[i]) continue;
        cand.push_back({squared_distance(p, cloud.points[i]), static_cast<uint32_t>(i)});
      }
    }
    const bool whole_image = x0 == 0 && y0 == 0 && x1 == cloud.width - 1 && y1 == cloud.height - 1;
    result.radius_px = radius;
    if (cand.size() >= k) {
      std::nth_element(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(k - 1), cand.end());
      const double dk2 = cand[k - 1].sq_distance;
      const double bound = outside_window_distance_bound(cloud, x, y, x0, x1, y0, y1);
      const bool certified = dk2 <= bound * bound * (1.0 - kCertificateMargin);
      if (certified || whole_image || radius >= config.max_radius_px) {
        std::sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(k));
        result.neighbours = std::span<const Neighbour>(cand.data(), k);
        result.status = (certified || whole_image) ? KnnStatus::exact : KnnStatus::window_limited;
        return result;
      }
      // B grows about linearly with the radius: jump to the radius where B would reach d_k (the
      // true d_k can only be smaller in the larger window), at least by 2 pixels.
      const double needed = (radius + 1) * std::sqrt(dk2) / std::max(bound, 1e-12) * 1.05;
      const int next = needed > config.max_radius_px ? config.max_radius_px
                                                     : static_cast<int>(std::ceil(needed));
      radius = std::min(config.max_radius_px, std::max(radius + 2, next));
    } else {
      if (whole_image || radius >= config.max_radius_px) {
        std::sort(cand.begin(), cand.end());
        result.neighbours = std::span<const Neighbour>(cand.data(), cand.size());
        result.status = KnnStatus::too_few;
        return result;
      }
      radius = std::min(config.max_radius_px, radius * 2);  // a hole: grow the window
    }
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
