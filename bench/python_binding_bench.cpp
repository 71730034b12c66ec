// The C++ side of the Python binding's cost (issue 14, Performance): the same push-style
// integration that binfuse.TsdfVolume.integrate / binfuse.PsdfVolume.integrate run, called
// from C++ on the same frames. bench/python_binding_bench.py runs this executable and the Python
// loop on the same 1280x1024 views, side by side, and writes docs/bench/python_binding.json.
//
// The scene (a ROBI folder or frame manifest, read by io::open_depth_sequence as
// binfuse.open_depth_sequence reads it) comes from the environment variable
// BINFUSE_BENCH_FRAMES; voxel 0.5 mm, truncation 1.5 mm, block 8 (the bench_fusion "bin"
// settings), the module's defaults for everything else. One iteration fuses every frame into a
// fresh volume; the counter "frames" gives the per-view time.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <limits>

#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/depth_sequence.h"

namespace {

using namespace binfuse;

constexpr double kVoxelMm = 0.5, kTruncationMm = 1.5;
constexpr int kBlockSize = 8;

struct Frames {
  Camera camera;
  std::vector<DepthImage> depth;
  std::vector<Pose> poses;
  FloatImage sigma, pi;  // constant maps, as the Python side passes them
};

const Frames* frames() {
  static const Frames* f = []() -> const Frames* {
    const char* path = std::getenv("BINFUSE_BENCH_FRAMES");
    if (path == nullptr || *path == '\0') return nullptr;
    auto* out = new Frames;
    const auto seq = io::open_depth_sequence(path);
    out->camera = seq->camera();
    for (size_t i = 0; i < seq->size(); ++i) {
      io::DepthFrame frame = seq->load(i);
      out->depth.push_back(frame.depth_mm);
      out->poses.push_back(frame.T_world_camera);
    }
    out->sigma = FloatImage(out->camera.height, out->camera.width, 0.3f);
    out->pi = FloatImage(out->camera.height, out->camera.width, 0.8f);
    return out;
  }();
  return f;
}

// What binfuse.TsdfVolume / PsdfVolume(voxel_mm=0.5, truncation_mm=1.5) configure.
fusion::IntegrationConfig integration() {
  fusion::IntegrationConfig c = fusion::MethodConfig{}.integration;
  c.truncation_mm = kTruncationMm;
  c.depth_min_mm = 0.0;
  c.depth_max_mm = std::numeric_limits<double>::infinity();
  return c;
}

void set_counters(benchmark::State& state, const Frames& f, size_t blocks) {
  state.SetLabel(std::to_string(f.camera.width) + "x" + std::to_string(f.camera.height));
  state.counters["frames"] = static_cast<double>(f.depth.size());
  state.counters["blocks"] = static_cast<double>(blocks);
}

void BM_Integrate_cxx_tsdf(benchmark::State& state) {
  const Frames* f = frames();
  if (f == nullptr) return state.SkipWithError("BINFUSE_BENCH_FRAMES is not set");
  const fusion::IntegrationConfig config = integration();
  const fusion::TsdfPolicy policy(fusion::MethodConfig{}.tsdf);
  size_t blocks = 0;
  for (auto _ : state) {
    fusion::SparseGrid<fusion::TsdfVoxel> grid(fusion::GridConfig{kVoxelMm, kBlockSize});
    for (size_t i = 0; i < f->depth.size(); ++i) fusion::integrate(grid, f->depth[i], f->camera, f->poses[i], config, policy);
    blocks = grid.num_blocks();
    benchmark::DoNotOptimize(grid.block(0));
  }
  set_counters(state, *f, blocks);
}

// As PsdfVolume.integrate(depth, camera, T, sigma_mm=..., inlier_probability=...): the observation
// is built and validated, then fused.
void BM_Integrate_cxx_psdf(benchmark::State& state) {
  const Frames* f = frames();
  if (f == nullptr) return state.SkipWithError("BINFUSE_BENCH_FRAMES is not set");
  const fusion::IntegrationConfig config = integration();
  fusion::MethodConfig method;
  method.method = fusion::FusionMethod::Psdf;
  method.integration.truncation_mm = kTruncationMm;
  const fusion::PsdfConfig psdf = method.psdf_config();
  size_t blocks = 0;
  for (auto _ : state) {
    fusion::SparseGrid<fusion::PsdfVoxel> grid(fusion::GridConfig{kVoxelMm, kBlockSize});
    for (size_t i = 0; i < f->depth.size(); ++i) {
      const fusion::Observation obs = fusion::build_observation("", f->depth[i], f->camera, f->poses[i], f->sigma, f->pi);
      obs.validate("psdf");
      const fusion::PsdfPolicy policy(psdf, obs.sigma_mm, obs.inlier_probability);
      fusion::integrate(grid, obs.depth_mm, obs.camera, obs.T_world_camera, config, policy);
    }
    blocks = grid.num_blocks();
    benchmark::DoNotOptimize(grid.block(0));
  }
  set_counters(state, *f, blocks);
}

}  // namespace

BENCHMARK(BM_Integrate_cxx_tsdf)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Integrate_cxx_psdf)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK_MAIN();
