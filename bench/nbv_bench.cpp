// Next-best-view performance (issue 15): choosing the next view among the 88 candidates of the
// full-bin dome with a 0.5 mm PSDF volume of a full bin (budget: 0.5 s on 2 cores), and the
// planner's per-step update of its utility grid after fusing one view. The bin is the analytic demo
// bin (spheres and boxes; exact depth + 0.1 mm noise, constant sigma and pi) imaged at full
// resolution from the simulator's dome poses; 12 of them are fused first, as after a 12-view plan.
// Run on 2 cores (BINFUSE_THREADS to change).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/parallel.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/nbv/match_model.h"
#include "binfuse/nbv/view_utility.h"
#include "binfuse/sim/dome.h"

namespace binfuse::nbv {
namespace {

int bench_threads() {
  const char* t = std::getenv("BINFUSE_THREADS");
  return t ? std::atoi(t) : 2;
}

fusion::Observation view(const AnalyticScene& scene, const Camera& cam, const Pose& T, uint64_t seed) {
  fusion::Observation o;
  o.camera = cam;
  o.T_world_camera = T;
  o.depth_mm = scene.render_depth(cam, T, DepthRenderConfig{0.1, seed});
  o.sigma_mm = FloatImage(cam.height, cam.width, 0.3f);
  o.inlier_probability = FloatImage(cam.height, cam.width, 0.9f);
  return o;
}

struct Fixture {
  StereoRig rig = StereoRig::ensenso_default();
  AnalyticScene scene = AnalyticScene::demo_bin();
  std::vector<sim::DomeView> dome = sim::make_dome(sim::DomeConfig::full_bin());
  fusion::SparseGrid<fusion::PsdfVoxel> grid;  // 0.5 mm, 8^3 blocks
  fusion::PsdfConfig psdf;
  fusion::IntegrationConfig integration;
  std::unique_ptr<UtilityGrid> utility;
  std::vector<SensorPose> candidates;
  fusion::Observation next;
  Fixture() {
    const Eigen::AlignedBox3d bin(Eigen::Vector3d(-140, -95, -2), Eigen::Vector3d(140, 95, 130));
    utility = std::make_unique<UtilityGrid>(bin, grid.config(), integration.truncation_mm, psdf.kappa,
                                            MatchModel::built_in().overall_rate());
    for (size_t i = 0; i < 12; ++i) {
      const fusion::Observation o = view(scene, rig.left, dome[i * 7].T_world_camera, i + 1);
      const fusion::PsdfPolicy policy(psdf, o.sigma_mm, o.inlier_probability);
      fusion::integrate(grid, o.depth_mm, o.camera, o.T_world_camera, integration, policy);
      utility->carve(o.depth_mm, o.camera, o.T_world_camera, o.sigma_mm);
    }
    utility->refresh(grid);
    for (const auto& v : dome) candidates.push_back(sensor_pose(v.T_world_camera, rig.baseline_mm));
    next = view(scene, rig.left, dome[5].T_world_camera, 99);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ChooseNextViewOf88(benchmark::State& state) {
  ThreadLimit threads(bench_threads());
  Fixture& f = fixture();
  const MatchModel& model = MatchModel::built_in();
  size_t rays = 0;
  for (auto _ : state) {
    const auto u = view_utilities(*f.utility, model, f.rig.left, f.candidates);
    rays = 0;
    for (const auto& x : u) rays += x.rays;
    benchmark::DoNotOptimize(u.data());
  }
  state.counters["candidates"] = static_cast<double>(f.candidates.size());
  state.counters["rays_per_candidate"] = static_cast<double>(rays) / static_cast<double>(f.candidates.size());
  state.counters["blocks"] = static_cast<double>(f.grid.num_blocks());
  state.counters["budget_s"] = 0.5;
}
BENCHMARK(BM_ChooseNextViewOf88)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// After fusing a view: carve its free space and refresh the blocks it touched (the volume itself is
// integrated once outside the loop; the refresh reads it).
void BM_UtilityUpdateAfterOneView(benchmark::State& state) {
  ThreadLimit threads(bench_threads());
  Fixture& f = fixture();
  size_t valid = 0;
  const auto keys = fusion::detail::touched_block_keys(f.next.depth_mm, f.next.camera, f.next.T_world_camera, f.integration,
                                                       0.5 * 8, valid);
  for (auto _ : state) {
    f.utility->carve(f.next.depth_mm, f.next.camera, f.next.T_world_camera);
    f.utility->refresh(f.grid, keys);
  }
  state.counters["touched_blocks"] = static_cast<double>(keys.size());
}
BENCHMARK(BM_UtilityUpdateAfterOneView)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace
}  // namespace binfuse::nbv

BENCHMARK_MAIN();
