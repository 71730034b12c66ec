// Simulator performance (issue 3): one view at full and half scale (render left + right pattern
// images + SGBM matcher), the generator's complete view (pattern, projector off, sprayed pair,
// two matchers, visibility), a whole 88-view full bin at 0.5 scale, and the renderer's rays per
// second against Embree's own single-ray figure (rtcIntersect1 of camera rays, no shading) on the
// same scene as the ceiling. Run on 2 cores: bench_sim --benchmark_counters_tabular=true
// (set BINFUSE_THREADS to change the thread count; default 2).
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>

#include "binfuse/core/parallel.h"
#include "binfuse/sim/dome.h"
#include "binfuse/sim/generator.h"
#include "binfuse/sim/matcher.h"
#include "binfuse/sim/pile.h"
#include "binfuse/sim/realism.h"
#include "binfuse/sim/renderer.h"
#include "binfuse/sim/simulated_view.h"

namespace binfuse::sim {
namespace {

// CPU seconds of the whole process (every thread), so that a loaded machine's wall time can be
// told apart from the work itself.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

int bench_threads() {
  const char* t = std::getenv("BINFUSE_THREADS");
  return t ? std::atoi(t) : 2;
}

// A full bin of gears (18 parts, fixed seed), built once.
struct BenchScene {
  SimScene scene;
  std::unique_ptr<RayScene> rays;
  std::vector<DomeView> views = make_dome(DomeConfig::full_bin());
  BenchScene() {
    scene.parts.push_back(make_part("Gear"));
    PileConfig pile;
    pile.seed = 1;
    scene.objects = drop_pile(scene, 0, pile).objects;
    rays = std::make_unique<RayScene>(scene);
  }
};

BenchScene& bench_scene() {
  static BenchScene s;
  return s;
}

void BM_ViewPatternPairAndMatcher(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  BenchScene& s = bench_scene();
  const StereoRig rig = StereoRig::ensenso_default().scaled(scale);
  const DomeView& view = s.views[static_cast<size_t>(state.range(1))];
  RenderConfig config;
  config.projector_off_images = false;
  config.sprayed_images = false;
  uint64_t rays = 0;
  for (auto _ : state) {
    const ViewImages v = render_view(*s.rays, rig, view.T_world_camera, config, 1);
    const DepthImage d = match_depth(v.pattern_left, v.pattern_right, rig,
                                     shift_range_for_bin(rig, view.T_world_camera, s.scene.bin), MatcherConfig{});
    benchmark::DoNotOptimize(d.data);
    rays += v.rays_cast;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["threads"] = bench_threads();
}
BENCHMARK(BM_ViewPatternPairAndMatcher)->Args({100, 0})->Args({100, 40})->Args({50, 0})->Args({50, 40})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_RenderOnly(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  BenchScene& s = bench_scene();
  const StereoRig rig = StereoRig::ensenso_default();
  RenderConfig config;
  config.projector_off_images = false;
  config.sprayed_images = false;
  uint64_t rays = 0;
  for (auto _ : state) {
    const ViewImages v = render_view(*s.rays, rig, s.views[40].T_world_camera, config, 1);
    rays += v.rays_cast;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// Embree's ceiling: camera rays of both cameras through rtcIntersect1, TBB over rows, no shading.
void BM_EmbreeSingleRayCeiling(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  BenchScene& s = bench_scene();
  const StereoRig rig = StereoRig::ensenso_default();
  const Pose left = s.views[40].T_world_camera;
  const Pose right = right_camera_pose(rig, left);
  RTCScene scene = s.rays->handle();
  uint64_t rays = 0;
  for (auto _ : state) {
    for (const auto& [cam, pose] : {std::pair{rig.left, left}, std::pair{rig.right, right}}) {
      const Eigen::Vector3f o = pose.translation().cast<float>();
      const Eigen::Matrix3f r = pose.linear().cast<float>();
      tbb::parallel_for(0, cam.height, [&, c = cam](int v) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (int u = 0; u < c.width; ++u) {
          const Eigen::Vector3f d = r * Eigen::Vector3f(static_cast<float>((u - c.cx) / c.fx),
                                                        static_cast<float>((v - c.cy) / c.fy), 1.0f);
          RTCRayHit rh{};
          rh.ray.org_x = o.x(), rh.ray.org_y = o.y(), rh.ray.org_z = o.z();
          rh.ray.dir_x = d.x(), rh.ray.dir_y = d.y(), rh.ray.dir_z = d.z();
          rh.ray.tfar = 1e30f;
          rh.ray.mask = 0xFFFFFFFFu;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &context, &rh);
          benchmark::DoNotOptimize(rh.hit.geomID);
        }
      });
      rays += static_cast<uint64_t>(cam.width) * static_cast<uint64_t>(cam.height);
    }
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EmbreeSingleRayCeiling)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// What the generator does per view (simulate_view, which the generator calls: all image pairs from
// one trace per camera, the raw and sprayed matchers, visibility, the right-visible mask) plus its
// realism bookkeeping; only the disk writes are left out. Issue 13's budget: 1.2 s at full scale.
void BM_GeneratorViewComplete(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  BenchScene& s = bench_scene();
  const StereoRig rig = StereoRig::ensenso_default().scaled(scale);
  const Pose pose = s.views[static_cast<size_t>(state.range(1))].T_world_camera;
  uint64_t rays = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    const SimulatedView v = simulate_view(*s.rays, rig, pose, s.scene.bin, RenderConfig{}, MatcherConfig{}, 1);
    RealismReport realism;
    realism.add_view(v.raw_depth, v.sprayed_depth, v.images.exact_depth, v.images.labels,
                     v.images.material_ids, s.rays->materials(), v.right_visible);
    benchmark::DoNotOptimize(realism.by_class().size());
    rays += v.images.rays_cast;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["process_cpu_s"] = (process_cpu_s() - cpu0) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_GeneratorViewComplete)->Args({100, 40})->Args({100, 0})->Args({50, 40})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Where the generator's full-scale view spends its time: each stage on its own, one after the
// other (counters in seconds of wall time per stage, *_cpu_s in CPU seconds of the whole process;
// the stages of simulate_view overlap).
void BM_GeneratorViewStages(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  BenchScene& s = bench_scene();
  const StereoRig rig = StereoRig::ensenso_default();
  const Pose pose = s.views[40].T_world_camera;
  double t_render = 0, t_match = 0, t_two = 0, t_match_1thread = 0, t_vis = 0, t_mask = 0, t_realism = 0;
  double cpu_render = 0, cpu_match_1thread = 0, cpu_two = 0;  // process CPU seconds
  using clock = std::chrono::steady_clock;
  const auto since = [](clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); };
  for (auto _ : state) {
    auto t0 = clock::now();
    double c0 = process_cpu_s();
    const ViewImages v = render_view(*s.rays, rig, pose, RenderConfig{}, 1);
    t_render += since(t0);
    cpu_render += process_cpu_s() - c0;
    const ShiftRange range = shift_range_for_bin(rig, pose, s.scene.bin);
    t0 = clock::now();
    const DepthImage raw = match_depth(v.pattern_left, v.pattern_right, rig, range, MatcherConfig{});
    t_match += since(t0);
    {
      const ThreadLimit one(1);
      t0 = clock::now();
      c0 = process_cpu_s();
      const DepthImage again = match_depth(v.sprayed_left, v.sprayed_right, rig, range, MatcherConfig{});
      t_match_1thread += since(t0);
      cpu_match_1thread += process_cpu_s() - c0;
    }
    t0 = clock::now();
    c0 = process_cpu_s();
    {
      DepthImage a, b;
      tbb::task_group both;
      both.run([&] { a = match_depth(v.pattern_left, v.pattern_right, rig, range, MatcherConfig{}); });
      both.run([&] { b = match_depth(v.sprayed_left, v.sprayed_right, rig, range, MatcherConfig{}); });
      both.wait();
    }
    t_two += since(t0);
    cpu_two += process_cpu_s() - c0;
    t0 = clock::now();
    const Visibility vis = compute_visibility(*s.rays, rig.left, pose, v.labels);
    t_vis += since(t0);
    t0 = clock::now();
    const cv::Mat_<uint8_t> mask = right_visible_mask(rig, v.exact_depth, v.exact_depth_right);
    t_mask += since(t0);
    t0 = clock::now();
    RealismReport realism;
    realism.add_view(raw, raw, v.exact_depth, v.labels, v.material_ids, s.rays->materials(), mask);
    t_realism += since(t0);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["render_s"] = t_render / n;
  state.counters["matcher_s"] = t_match / n;
  state.counters["matcher_1thread_s"] = t_match_1thread / n;
  state.counters["two_matchers_concurrent_s"] = t_two / n;
  state.counters["visibility_s"] = t_vis / n;
  state.counters["mask_s"] = t_mask / n;
  state.counters["realism_s"] = t_realism / n;
  state.counters["render_cpu_s"] = cpu_render / n;
  state.counters["matcher_1thread_cpu_s"] = cpu_match_1thread / n;
  state.counters["two_matchers_cpu_s"] = cpu_two / n;
}
BENCHMARK(BM_GeneratorViewStages)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// A whole full bin (pile + 88 views, written to disk) at 0.5 scale.
void BM_WholeBin88ViewsHalfScale(benchmark::State& state) {
  const ThreadLimit limit(bench_threads());
  const auto out = std::filesystem::temp_directory_path() / "binfuse_bench_sim";
  for (auto _ : state) {
    SimulationConfig c;
    c.out_dir = out;
    c.object = "Gear";
    c.scale = 0.5;
    c.overwrite = true;
    simulate(c);
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_WholeBin88ViewsHalfScale)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace binfuse::sim

BENCHMARK_MAIN();
