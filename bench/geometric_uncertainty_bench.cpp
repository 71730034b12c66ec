// Benchmark of geometric uncertainty (SPEC §5, issue 5 "Performance"): sigma_p for a full
// 1280x1024 depth map of an analytic scene (plane + sphere + box, z^2 depth noise, 1% outliers;
// about 1.3 M valid points), N = 24, on 2 threads. Peer: PCL's MovingLeastSquares with polynomial
// order 2 on the same cloud, its search radius chosen so that the mean neighbour count is N (MLS
// has no k), also on 2 threads. Built only when PCL is found.
#include <benchmark/benchmark.h>

#include <cmath>

#include "binfuse/core/parallel.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/geometry/knn.h"
#include "geometry/analytic_scene.h"

#ifdef BINFUSE_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
#endif

namespace {

using namespace binfuse;

// Benchmarks take (N, threads); the figure is threads = 2. The 1-thread runs give a ratio
// to the peer that a busy shared machine distorts less (no OpenMP spinning against other jobs).

struct Fixture {
  Camera camera = test::ensenso_left_camera(1.0);
  DepthImage depth;
  geometry::OrganisedCloud cloud;
  std::vector<Eigen::Vector3f> points;  // valid points only
  Fixture() {
    test::NoiseModel noise;
    noise.outlier_fraction = 0.01;
    depth = test::add_depth_noise(test::render_analytic_scene(camera), noise, 1);
    cloud = geometry::organised_cloud_from_depth(depth, camera);
    for (size_t i = 0; i < cloud.points.size(); ++i)
      if (cloud.valid[i]) points.push_back(cloud.points[i]);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_GeometricSigma_DepthMap(benchmark::State& state) {
  const Fixture& f = fixture();
  ThreadLimit limit(static_cast<int>(state.range(1)));
  geometry::GeometricUncertaintyConfig config;
  config.neighbours = static_cast<int>(state.range(0));
  geometry::GeometricUncertaintyResult r;
  for (auto _ : state) {
    r = geometry::geometric_uncertainty(f.depth, f.camera, config);
    benchmark::DoNotOptimize(r.sigma_mm.data);
  }
  state.counters["points"] = static_cast<double>(r.stats.points);
  state.counters["estimated"] = static_cast<double>(r.stats.estimated);
  state.counters["window_limited"] = static_cast<double>(r.stats.window_limited);
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(r.stats.points), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GeometricSigma_DepthMap)->Args({24, 2})->Args({24, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_GeometricSigma_KdTree(benchmark::State& state) {
  const Fixture& f = fixture();
  ThreadLimit limit(static_cast<int>(state.range(1)));
  geometry::GeometricUncertaintyConfig config;
  config.neighbours = static_cast<int>(state.range(0));
  geometry::PointCloudUncertainty r;
  for (auto _ : state) {
    r = geometry::geometric_uncertainty(f.points, Eigen::Vector3d::Zero(), config);
    benchmark::DoNotOptimize(r.sigma_mm.data());
  }
  state.counters["points"] = static_cast<double>(r.stats.points);
}
BENCHMARK(BM_GeometricSigma_KdTree)->Args({24, 2})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

#ifdef BINFUSE_HAVE_PCL
// Mean distance of the N-th nearest neighbour over a sample of points: MLS searches by radius, so
// this radius gives it about N neighbours on average.
double radius_for_mean_neighbours(const Fixture& f, int n) {
  geometry::KnnScratch scratch;
  double sum = 0.0;
  int count = 0;
  for (int y = 0; y < f.cloud.height; y += 17)
    for (int x = 0; x < f.cloud.width; x += 17) {
      if (!f.cloud.valid[f.cloud.index(x, y)]) continue;
      const auto r = geometry::window_knn(f.cloud, x, y, {n, 3, 32}, scratch);
      if (r.neighbours.size() < static_cast<size_t>(n)) continue;
      sum += std::sqrt(static_cast<double>(r.neighbours.back().sq_distance));
      ++count;
    }
  return count ? sum / count : 1.0;
}

void BM_PclMovingLeastSquares(benchmark::State& state) {
  const Fixture& f = fixture();
  const int n = static_cast<int>(state.range(0));
  auto input = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  input->reserve(f.points.size());
  for (const auto& p : f.points) input->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  const double radius = radius_for_mean_neighbours(f, n);
  pcl::PointCloud<pcl::PointNormal> output;
  for (auto _ : state) {
    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
    mls.setInputCloud(input);
    mls.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
    mls.setPolynomialOrder(2);
    mls.setSearchRadius(radius);
    mls.setComputeNormals(true);
    mls.setNumberOfThreads(static_cast<unsigned>(state.range(1)));
    mls.process(output);
    benchmark::DoNotOptimize(output.data());
  }
  state.counters["points"] = static_cast<double>(input->size());
  state.counters["radius_mm"] = radius;
}
BENCHMARK(BM_PclMovingLeastSquares)->Args({24, 2})->Args({24, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
#endif

}  // namespace

BENCHMARK_MAIN();
