// Tests of geometry/knn: the organised window search against the k-d tree and brute force.
#include "binfuse/geometry/knn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "binfuse/core/error.h"
#include "geometry/analytic_scene.h"

namespace binfuse::geometry {
namespace {

Camera small_camera(int w, int h, double f) {
  Camera c;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0 + 3.3;  // off-centre principal point, as the Ensenso's
  c.cy = (h - 1) / 2.0 - 2.1;
  c.width = w;
  c.height = h;
  return c;
}

// A wavy, slanted surface with random jitter (no exact distance ties), no holes.
DepthImage wavy_depth(const Camera& cam, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  DepthImage d(cam.height, cam.width);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      d(y, x) = static_cast<float>(400.0 + 0.3 * x + 0.8 * y + 6.0 * std::sin(x * 0.15) * std::cos(y * 0.2) +
                                   jitter(rng));
  return d;
}

// Brute force kNN over the valid points: sorted by (distance, index).
std::vector<Neighbour> brute_force(const std::vector<Eigen::Vector3f>& pts, const std::vector<uint8_t>& valid,
                                   const Eigen::Vector3f& q, size_t k) {
  std::vector<Neighbour> all;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!valid.empty() && !valid[i]) continue;
    const Eigen::Vector3f d = pts[i] - q;
    all.push_back({d.x() * d.x() + d.y() * d.y() + d.z() * d.z(), static_cast<uint32_t>(i)});
  }
  std::sort(all.begin(), all.end());
  all.resize(std::min(k, all.size()));
  return all;
}

std::vector<uint32_t> indices_of(std::span<const Neighbour> n) {
  std::vector<uint32_t> out;
  for (const auto& e : n) out.push_back(e.index);
  return out;
}

TEST(Knn, BackprojectionMatchesCamera) {
  const Camera cam = small_camera(20, 10, 100.0);
  DepthImage d(10, 20, 250.0f);
  d(3, 4) = 0.0f;
  d(5, 6) = std::numeric_limits<float>::quiet_NaN();
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  EXPECT_EQ(cloud.valid_count(), 198u);
  EXPECT_FALSE(cloud.valid[cloud.index(4, 3)]);
  const Eigen::Vector3f p = cloud.points[cloud.index(7, 2)];
  EXPECT_NEAR(p.x(), (7 - cam.cx) / 100.0 * 250.0, 1e-4);
  EXPECT_NEAR(p.y(), (2 - cam.cy) / 100.0 * 250.0, 1e-4);
  EXPECT_FLOAT_EQ(p.z(), 250.0f);
}

TEST(Knn, KdTreeEqualsBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  std::vector<Eigen::Vector3f> pts(3000);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const KdTree tree(pts);
  std::vector<Neighbour> got;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    tree.knn(query, 24, got);
    const auto want = brute_force(pts, {}, query, 24);
    ASSERT_EQ(indices_of(got), indices_of(want));
    tree.radius(query, 10.0f, got);
    std::vector<uint32_t> in_radius;
    for (size_t i = 0; i < pts.size(); ++i)
      if ((pts[i] - query).squaredNorm() <= 100.0f) in_radius.push_back(static_cast<uint32_t>(i));
    std::vector<uint32_t> got_idx = indices_of(got);
    std::sort(got_idx.begin(), got_idx.end());
    ASSERT_EQ(got_idx, in_radius);
  }
}

TEST(Knn, OrganisedEqualsKdTreeWithoutHoles) {
  const Camera cam = small_camera(90, 70, 300.0);
  const OrganisedCloud cloud = organised_cloud_from_depth(wavy_depth(cam, 3), cam);
  const KdTree tree(cloud.points);  // no holes: tree index == pixel index
  KnnScratch scratch;
  std::vector<Neighbour> ref;
  for (const int k : {7, 24, 50}) {
    const WindowKnnConfig config{k, 3, 32};
    size_t exact = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const WindowKnnResult r = window_knn(cloud, x, y, config, scratch);
        tree.knn(cloud.points[cloud.index(x, y)], k, ref);
        ASSERT_EQ(indices_of(r.neighbours), indices_of(ref)) << "pixel " << x << "," << y << " k " << k;
        ASSERT_EQ(r.neighbours.front().index, cloud.index(x, y));  // the point itself, distance 0
        exact += r.status == KnnStatus::exact;
      }
    EXPECT_EQ(exact, static_cast<size_t>(cam.width * cam.height)) << "k " << k;
  }
}

TEST(Knn, DistanceBoundIsALowerBound) {
  // Independent check of the exactness rule: no point outside the window is closer than B.
  const Camera cam = small_camera(60, 50, 200.0);
  const OrganisedCloud cloud = organised_cloud_from_depth(wavy_depth(cam, 5), cam);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> ux(0, 59), uy(0, 49), ur(1, 12);
  for (int trial = 0; trial < 300; ++trial) {
    const int x = ux(rng), y = uy(rng), r = ur(rng);
    const int x0 = std::max(0, x - r), x1 = std::min(59, x + r), y0 = std::max(0, y - r), y1 = std::min(49, y + r);
    const double bound = outside_window_distance_bound(cloud, x, y, x0, x1, y0, y1);
    double closest_outside = std::numeric_limits<double>::infinity();
    const Eigen::Vector3f p = cloud.points[cloud.index(x, y)];
    for (int yy = 0; yy < 50; ++yy)
      for (int xx = 0; xx < 60; ++xx)
        if (xx < x0 || xx > x1 || yy < y0 || yy > y1)
          closest_outside = std::min(closest_outside, static_cast<double>((cloud.points[cloud.index(xx, yy)] - p).norm()));
    ASSERT_LE(bound, closest_outside + 1e-6);
    // And the bound is tight: within a few pixels' footprint of the truth on this smooth surface.
    if (std::isfinite(closest_outside)) {
      ASSERT_GT(bound, 0.3 * closest_outside);
    }
  }
}

TEST(Knn, WindowGrowsAcrossHolesAndStaysExact) {
  const Camera cam = small_camera(80, 60, 300.0);
  DepthImage d = wavy_depth(cam, 9);
  // A 21x21 hole and a ring of random holes: the pixels at its border need larger windows.
  for (int y = 20; y <= 40; ++y)
    for (int x = 30; x <= 50; ++x) d(y, x) = 0.0f;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x)
      if (u(rng) < 0.3) d(y, x) = 0.0f;
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  std::vector<Eigen::Vector3f> valid_points;
  std::vector<uint32_t> pixel_of;
  for (size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.valid[i]) {
      valid_points.push_back(cloud.points[i]);
      pixel_of.push_back(static_cast<uint32_t>(i));
    }
  const KdTree tree(valid_points);
  KnnScratch scratch;
  std::vector<Neighbour> ref;
  const WindowKnnConfig config{24, 3, 32};
  int grown = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      if (!cloud.valid[cloud.index(x, y)]) continue;
      const WindowKnnResult r = window_knn(cloud, x, y, config, scratch);
      ASSERT_EQ(r.status, KnnStatus::exact);
      ASSERT_EQ(r.neighbours.size(), 24u);
      tree.knn(cloud.points[cloud.index(x, y)], 24, ref);
      std::vector<uint32_t> want;
      for (const auto& n : ref) want.push_back(pixel_of[n.index]);
      ASSERT_EQ(indices_of(r.neighbours), want) << x << "," << y;
      grown += r.radius_px > 3;
    }
  EXPECT_GT(grown, 100);
}

TEST(Knn, WarmStartAndOrderNeverChangeTheNeighbours) {
  // The analytic scene with noise and outliers (depth edges, steep box sides, flying points): the
  // warm-started, unsorted search the sigma loop uses gives the same sets as a cold sorted search.
  const Camera cam = test::ensenso_left_camera(0.125);
  test::NoiseModel model;
  model.outlier_fraction = 0.03;
  const DepthImage d = test::add_depth_noise(test::render_analytic_scene(cam), model, 8);
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  KnnScratch cold_scratch, warm_scratch;
  const WindowKnnConfig config{24, 3, 32};
  size_t compared = 0;
  for (int y = 0; y < cam.height; ++y) {
    KnnWarmStart warm;
    for (int x = 0; x < cam.width; ++x) {
      if (!cloud.valid[cloud.index(x, y)]) continue;
      const WindowKnnResult cold = window_knn(cloud, x, y, config, cold_scratch);
      const WindowKnnResult hot = window_knn(cloud, x, y, config, warm_scratch, warm, false);
      warm = KnnWarmStart::from(hot);
      ASSERT_EQ(cold.status, hot.status);
      std::vector<uint32_t> a = indices_of(cold.neighbours), b = indices_of(hot.neighbours);
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      ASSERT_EQ(a, b) << x << "," << y;
      ++compared;
    }
  }
  EXPECT_GT(compared, 15000u);
}

TEST(Knn, DistanceTiesAndLargeKMatchBruteForce) {
  // A fronto-parallel plane without noise, principal point on a pixel: many candidates share a
  // squared distance exactly, so the (distance, index) order decides. k = 70 exceeds the rank
  // selection's limit of 64 (nth_element path) and k = 24 exercises the warm start's split into
  // sure candidates and the band; both, warm-started or cold, must equal brute force.
  Camera cam = small_camera(41, 37, 300.0);
  cam.cx = 20.0;
  cam.cy = 18.0;
  const DepthImage d(37, 41, 400.0f);
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  KnnScratch cold_scratch, warm_scratch;
  for (const int k : {7, 24, 70}) {
    const WindowKnnConfig config{k, 3, 32};
    for (int y = 0; y < cam.height; ++y) {
      KnnWarmStart warm;
      for (int x = 0; x < cam.width; ++x) {
        const auto want = brute_force(cloud.points, cloud.valid, cloud.points[cloud.index(x, y)],
                                      static_cast<size_t>(k));
        const WindowKnnResult cold = window_knn(cloud, x, y, config, cold_scratch);
        ASSERT_EQ(indices_of(cold.neighbours), indices_of(want)) << x << "," << y << " k " << k;
        const WindowKnnResult hot = window_knn(cloud, x, y, config, warm_scratch, warm, false);
        warm = KnnWarmStart::from(hot);
        std::vector<uint32_t> got = indices_of(hot.neighbours), sorted_want = indices_of(want);
        std::sort(got.begin(), got.end());
        std::sort(sorted_want.begin(), sorted_want.end());
        ASSERT_EQ(got, sorted_want) << x << "," << y << " k " << k;
        ASSERT_EQ(hot.status, cold.status);
      }
    }
  }
}

TEST(Knn, IsolatedPixelHasTooFewNeighbours) {
  const Camera cam = small_camera(100, 100, 300.0);
  DepthImage d(100, 100, 0.0f);
  d(50, 50) = 400.0f;
  for (int x = 0; x < 5; ++x) d(10, 10 + x) = 400.0f;
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  KnnScratch scratch;
  const WindowKnnResult r = window_knn(cloud, 50, 50, {24, 3, 10}, scratch);
  EXPECT_EQ(r.status, KnnStatus::too_few);
  EXPECT_EQ(r.neighbours.size(), 1u);
  EXPECT_EQ(r.radius_px, 10);
  // k = 5 on the row of 5 pixels: exactly those.
  const WindowKnnResult row = window_knn(cloud, 12, 10, {5, 3, 40}, scratch);
  EXPECT_EQ(row.status, KnnStatus::exact);
  EXPECT_EQ(row.neighbours.size(), 5u);
}

TEST(Knn, WindowLimitedWhenCapped) {
  // A steep slope seen nearly edge-on: 3D neighbours lie far apart in the image; with a tiny cap
  // the search must stop and say so instead of claiming exactness.
  const Camera cam = small_camera(40, 40, 300.0);
  DepthImage d(40, 40);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) d(y, x) = static_cast<float>(400.0 + 20.0 * x);
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  KnnScratch scratch;
  const WindowKnnResult r = window_knn(cloud, 20, 20, {24, 1, 2}, scratch);
  EXPECT_EQ(r.status, KnnStatus::window_limited);
  EXPECT_EQ(r.neighbours.size(), 24u);
}

TEST(Knn, BadInputIsAnError) {
  const Camera cam = small_camera(20, 10, 100.0);
  EXPECT_THROW(organised_cloud_from_depth(DepthImage(11, 20, 1.0f), cam), Error);
  EXPECT_THROW(organised_cloud_from_depth(DepthImage(), cam), Error);
  EXPECT_THROW((WindowKnnConfig{0, 3, 32}.validate("knn")), Error);
  EXPECT_THROW((WindowKnnConfig{24, 5, 4}.validate("knn")), Error);
  EXPECT_THROW((WindowKnnConfig{24, 3, 257}.validate("knn")), Error);
  EXPECT_NO_THROW((WindowKnnConfig{24, 3, 256}.validate("knn")));
  std::vector<Eigen::Vector3f> bad{{0, 0, 0}, {std::nanf(""), 0, 0}};
  EXPECT_THROW(KdTree{bad}, Error);
}

}  // namespace
}  // namespace binfuse::geometry
