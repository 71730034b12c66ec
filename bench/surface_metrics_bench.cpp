// Evaluation speed (issue 7): a full-scale-sized case, about 2 M ground-truth samples (0.25 mm on
// a grid of posed Gear parts) and 1 M reconstructed vertices (the surface with 0.3 mm noise plus 3 %
// vertices 3-10 mm off). binfuse's evaluate_surface in full, and its exact closest-point query
// against Open3D's RaycastingScene::ComputeDistance (Embree inside) on the same 1 M points.
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include <memory>
#include <random>

#include "binfuse/core/parallel.h"
#include "binfuse/eval/surface_metrics.h"
#include "binfuse/sim/mesh_builder.h"
#include "binfuse/sim/parts.h"
#ifdef BINFUSE_HAVE_OPEN3D_PEER
#include "open3d_distance.h"
#endif

namespace binfuse {
namespace {

struct Case {
  Mesh truth_mesh;
  eval::TruthSurface truth;
  Mesh reconstruction;
};

const Case& full_scale_case() {
  static const std::unique_ptr<Case> c = [] {
    auto out = std::make_unique<Case>();
    const sim::PartModel gear = sim::make_part("Gear");
    std::vector<int32_t> labels;
    for (int k = 0; k < 64 && (out->truth.samples.size() < 2'000'000); ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(60.0 * (k % 8), 60.0 * (k / 8), 0.0);
      const Mesh posed = sim::transformed(gear.mesh, T);
      const auto base = static_cast<uint32_t>(out->truth_mesh.vertices.size());
      out->truth_mesh.vertices.insert(out->truth_mesh.vertices.end(), posed.vertices.begin(), posed.vertices.end());
      for (const auto& t : posed.triangles) {
        out->truth_mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        labels.push_back(k + 1);
      }
      eval::sample_surface(out->truth_mesh, labels, 0.25, 1, out->truth.samples, out->truth.sample_labels);
    }
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 0.3f);
    std::uniform_real_distribution<float> far(3.0f, 10.0f), unit(0.0f, 1.0f);
    const size_t stride = std::max<size_t>(1, out->truth.samples.size() / 1'000'000);
    for (size_t i = 0; i < out->truth.samples.size(); i += stride) {
      Eigen::Vector3f p = out->truth.samples[i];
      p.z() += unit(rng) < 0.03f ? far(rng) : noise(rng);
      out->reconstruction.vertices.push_back(p);
    }
    out->truth.samples_drawn = out->truth.samples.size();
    out->truth.object_extent_mm = 600.0;
    out->truth.surface = std::make_unique<eval::ClosestPointSurface>(out->truth_mesh, labels);
    return out;
  }();
  return *c;
}

void BM_EvaluateSurface(benchmark::State& state) {
  const Case& c = full_scale_case();
  ThreadLimit threads(static_cast<int>(state.range(0)));
  eval::SurfaceMetrics m;
  for (auto _ : state) m = eval::evaluate_surface(c.reconstruction, c.truth);
  state.counters["vertices"] = static_cast<double>(c.reconstruction.vertices.size());
  state.counters["truth_samples"] = static_cast<double>(c.truth.samples.size());
  state.counters["truth_triangles"] = static_cast<double>(c.truth_mesh.triangles.size());
  state.counters["mean_distance_mm"] = m.mean_distance_mm;
  state.counters["outlier_pct_of_vertices"] = m.outlier_pct_of_vertices;
}
BENCHMARK(BM_EvaluateSurface)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The closest-point distances of the 1 M vertices alone, 2 threads (Open3D's call runs with its
// own threading over the 2 cores).
void BM_ClosestPointDistance_Binfuse(benchmark::State& state) {
  const Case& c = full_scale_case();
  ThreadLimit threads(static_cast<int>(state.range(0)));
  std::vector<float> d(c.reconstruction.vertices.size());
  for (auto _ : state) {
    tbb::parallel_for(size_t{0}, d.size(), [&](size_t i) { d[i] = c.truth.surface->closest(c.reconstruction.vertices[i]).distance; });
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["points"] = static_cast<double>(d.size());
}
BENCHMARK(BM_ClosestPointDistance_Binfuse)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

#ifdef BINFUSE_HAVE_OPEN3D_PEER
void BM_ClosestPointDistance_Open3d(benchmark::State& state) {
  const Case& c = full_scale_case();
  std::vector<float> d;
  for (auto _ : state) {
    d = peers::open3d_point_to_mesh_distance(c.truth_mesh, c.reconstruction.vertices);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["points"] = static_cast<double>(d.size());
}
BENCHMARK(BM_ClosestPointDistance_Open3d)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
#endif

}  // namespace
}  // namespace binfuse

BENCHMARK_MAIN();
