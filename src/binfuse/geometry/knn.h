// Exact 3D k nearest neighbours for the point cloud of one depth map (SPEC §5, issue 5 item 1).
//
// Two searches that give the same neighbours:
//  - window_knn(): the organised path. The depth map is organised, so the candidates of a pixel are
//    the valid pixels of an image window around it, ranked by exact 3D distance. The window grows
//    until the result is certified to be the true 3D kNN over the whole depth map (exactness rule
//    below) or a size limit is reached.
//  - KdTree: nanoflann's k-d tree over any point set; the exact reference and the path for
//    unorganised clouds.
//
// Exactness rule of the window search. Every pixel outside the window [x0,x1] x [y0,y1] lies at a
// column >= x1+1, a column <= x0-1, a row >= y1+1 or a row <= y0-1, so its 3D point lies in one of
// four half-spaces bounded by the planes through the camera centre that contain the rays of column
// x1+1, x0-1, row y1+1 and row y0-1 (a side clipped by the image border has no points beyond it).
// The query point lies outside all four half-spaces, so no point outside the window is closer to it
// than B = the smallest distance from the query point to those planes. When the k-th candidate
// distance d_k satisfies d_k <= B (with a relative safety margin for float rounding), the k
// candidates are the exact 3D kNN of the whole cloud. Otherwise the window grows (directly to the
// radius at which B would reach d_k), and also while it holds fewer than k valid pixels (holes).
// At max_radius_px the search stops: the result is then exact within that window (status
// window_limited), which SPEC §5 allows, and it is counted by the caller.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"

namespace binfuse::geometry {

// The point cloud of one depth map in image order: points[y * width + x] is the camera-frame point
// (mm) behind pixel (x, y); valid[...] is 1 where the pixel has depth (the point is NaN otherwise).
struct OrganisedCloud {
  int width = 0;
  int height = 0;
  Camera camera;
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> valid;

  size_t index(int x, int y) const {
    return static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
  }
  size_t valid_count() const;
};

// Back-projects a depth map (mm; 0 / NaN invalid) with its camera. Throws binfuse::Error when the
// camera is unusable or its size differs from the depth map's.
OrganisedCloud organised_cloud_from_depth(const DepthImage& depth_mm, const Camera& camera);

// One neighbour: its index into the cloud and its squared 3D distance (mm^2) to the query.
// Neighbour lists are sorted by (sq_distance, index), so ties are broken the same way everywhere.
struct Neighbour {
  float sq_distance = 0.0f;
  uint32_t index = 0;
};
inline bool operator<(const Neighbour& a, const Neighbour& b) {
  return a.sq_distance < b.sq_distance || (a.sq_distance == b.sq_distance && a.index < b.index);
}

struct WindowKnnConfig {
  int neighbours = 24;        // k; the query point itself is included (at distance 0)
  int initial_radius_px = 3;  // half-size of the first window (7 x 7 pixels)
  int max_radius_px = 32;     // the window never grows beyond (2 * 32 + 1)^2 pixels
  // Throws binfuse::Error naming `where` for k < 1, radii < 1, initial > max or max > 256 (the
  // candidate buffer holds a whole window: 513^2 keys at most).
  void validate(const std::string& where) const;
};

enum class KnnStatus : uint8_t {
  exact,           // certified equal to the 3D kNN over the whole depth map
  window_limited,  // k neighbours found, exact within the largest window only
  too_few,         // fewer than k valid pixels within the largest window
};

// Per-thread memory of window_knn, reused from pixel to pixel (no per-pixel allocation).
struct KnnScratch {
  // Candidates as 64-bit keys (float bits of the squared distance << 32 | index): non-negative
  // floats order like their bit patterns, so integer comparison ranks by (distance, index) without
  // branches on two fields.
  std::vector<uint64_t> keys;
  std::vector<uint64_t> band;         // warm-started candidates that need ranking
  std::vector<Neighbour> neighbours;  // the result, decoded
};

struct WindowKnnResult {
  // k (or fewer when too_few) neighbours, views the scratch. Sorted by (distance, index) when
  // `sorted` was asked for; otherwise in an unspecified but deterministic order (the same for
  // the same cloud, pixel and warm start).
  std::span<const Neighbour> neighbours;
  KnnStatus status = KnnStatus::too_few;
  int radius_px = 0;  // the window's final half-size
};

// Speed hints from the previous pixel (they never change the neighbour set, see window_knn).
struct KnnWarmStart {
  int radius_px = 0;              // first window half-size (0: config.initial_radius_px)
  float kth_sq_distance = 0.0f;   // a guess of d_k^2 (0: none)
  static KnnWarmStart from(const WindowKnnResult& r) {
    if (r.status != KnnStatus::exact || r.neighbours.empty()) return {};
    float worst = 0.0f;
    for (const auto& n : r.neighbours) worst = std::max(worst, n.sq_distance);
    return {r.radius_px, worst};
  }
};

// The k nearest valid points of pixel (x, y), which must be valid, by the window search above.
// The warm start (the previous pixel's radius and d_k^2) only changes the speed, never the
// neighbour set: a certified result is the true kNN whatever window certified it, the other
// outcomes depend on max_radius_px only, and a d_k guess is only used to pre-filter candidates
// when at least k of them pass it (then the k nearest all pass it).
WindowKnnResult window_knn(const OrganisedCloud& cloud, int x, int y,
                           const WindowKnnConfig& config, KnnScratch& scratch,
                           KnnWarmStart warm = {}, bool sorted = true);

// Lower bound B (mm) of the 3D distance from the point of pixel (x, y) to any point whose pixel is
// outside the window [x0, x1] x [y0, y1] (infinity when the window covers the whole image).
double outside_window_distance_bound(const OrganisedCloud& cloud, int x, int y, int x0, int x1,
                                     int y0, int y1);

// Static k-d tree (nanoflann) over a copy of a point set.
class KdTree {
 public:
  explicit KdTree(std::span<const Eigen::Vector3f> points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  size_t size() const;
  const std::vector<Eigen::Vector3f>& points() const;
  // The min(k, size) nearest points of query, sorted by (sq_distance, index); out is overwritten
  // (its capacity is reused).
  void knn(const Eigen::Vector3f& query, int k, std::vector<Neighbour>& out) const;
  // All points within radius_mm of query, sorted by (sq_distance, index).
  void radius(const Eigen::Vector3f& query, float radius_mm, std::vector<Neighbour>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace binfuse::geometry
