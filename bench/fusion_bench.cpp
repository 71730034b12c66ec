// Fusion benchmarks (issue 2): binfuse TSDF integration and meshing side by side with Open3D 0.16
// (VoxelBlockGrid on the CPU and ScalableTSDFVolume) on the same frames, voxel size, truncation
// and block size:
//   7scenes  50 real Kinect v1 frames, 640x480, 10 mm voxels, 30 mm truncation
//   bin      6 views of the analytic bin rendered at 1280x1024 (Ensenso rig), 0.5 mm voxels, 1.5 mm truncation
// Counters: ms_per_frame, blocks, bytes_per_voxel. scripts/bench.sh turns the JSON into
// docs/benchmarks.md with ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/depth_sequence.h"
#include "open3d_tsdf.h"

namespace {

using namespace binfuse;

struct Dataset {
  std::string name;
  Camera camera;
  std::vector<DepthImage> depth;
  std::vector<Pose> poses;
  double voxel_mm = 0;
  double truncation_mm = 0;
};

const Dataset& seven_scenes() {
  static const Dataset d = [] {
    Dataset out;
    out.name = "7scenes";
    const auto seq = io::open_depth_sequence(std::filesystem::path(BINFUSE_SOURCE_DIR) /
                                             "data/manifests/7scenes-frames-150-199.json");
    out.camera = seq->camera();
    for (size_t i = 0; i < seq->size(); ++i) {
      auto f = seq->load(i);
      out.depth.push_back(f.depth_mm);
      out.poses.push_back(f.T_world_camera);
    }
    out.voxel_mm = 10.0;
    out.truncation_mm = 30.0;
    return out;
  }();
  return d;
}

const Dataset& bin() {
  static const Dataset d = [] {
    Dataset out;
    out.name = "bin";
    out.camera = StereoRig::ensenso_default().left;
    const AnalyticScene scene = AnalyticScene::demo_bin();
    out.poses = dome_poses(6, {0, 0, 0}, 450.0, 45.0);
    unsigned long long seed = 1;
    for (const Pose& p : out.poses) out.depth.push_back(scene.render_depth(out.camera, p, {0.1, seed++}));
    out.voxel_mm = 0.5;
    out.truncation_mm = 1.5;
    return out;
  }();
  return d;
}

const Dataset& dataset(int64_t which) { return which == 0 ? seven_scenes() : bin(); }

void set_common_counters(benchmark::State& state, const Dataset& d, size_t frames_done, size_t blocks,
                         size_t bytes_per_voxel) {
  state.SetLabel(d.name);
  // Per-iteration time / frames = time per frame (computed by scripts/bench_report.py).
  state.counters["frames"] = static_cast<double>(frames_done) / static_cast<double>(state.iterations());
  state.counters["blocks"] = static_cast<double>(blocks);
  state.counters["bytes_per_voxel"] = static_cast<double>(bytes_per_voxel);
}

// All frames of a dataset fused into a fresh binfuse grid with the given policy.
template <typename Policy>
fusion::SparseGrid<typename Policy::Voxel> fuse_all(const Dataset& d, const Policy& policy) {
  fusion::SparseGrid<typename Policy::Voxel> grid(fusion::GridConfig{d.voxel_mm, 8});
  fusion::IntegrationConfig config;
  config.truncation_mm = d.truncation_mm;
  for (size_t i = 0; i < d.depth.size(); ++i) fusion::integrate(grid, d.depth[i], d.camera, d.poses[i], config, policy);
  return grid;
}

void BM_Integrate_binfuse_tsdf(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  size_t frames = 0, blocks = 0;
  for (auto _ : state) {
    const auto grid = fuse_all(d, fusion::TsdfPolicy{});
    frames += d.depth.size();
    blocks = grid.num_blocks();
    benchmark::DoNotOptimize(grid.block(0));
  }
  set_common_counters(state, d, frames, blocks, sizeof(fusion::TsdfVoxel));
}

// PSDF (SPEC §7) in the same engine; sigma and pi maps are per-pixel inputs (here constant, the
// cost of computing them is measured by bench_stereo and bench_geometry).
void BM_Integrate_binfuse_psdf(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  const FloatImage sigma(d.camera.height, d.camera.width, 0.3f), pi(d.camera.height, d.camera.width, 0.8f);
  size_t frames = 0, blocks = 0;
  fusion::PsdfConfig psdf;
  psdf.truncation_mm = d.truncation_mm;
  const fusion::PsdfPolicy policy(psdf, sigma, pi);
  for (auto _ : state) {
    const auto grid = fuse_all(d, policy);
    frames += d.depth.size();
    blocks = grid.num_blocks();
    benchmark::DoNotOptimize(grid.block(0));
  }
  set_common_counters(state, d, frames, blocks, sizeof(fusion::PsdfVoxel));
}

// The same integration with the grid's blocks allocated and first touched before the timing, as
// the Open3D peer's map and voxel buffers are (range(0): 0 = 7scenes, 1 = bin): each iteration
// resets the voxels of a grid that already holds every block the frames reach (outside the
// timing), so the time is the voxel loop and the block look-ups alone. On this VM fresh memory
// costs about 2.4 ms per MB at first touch with 4 KB pages, 1.6 ms per MB with huge pages, which
// the rows above pay for every block and Open3D's peer does not.
template <typename Policy>
void reintegrate(benchmark::State& state, const Dataset& d, const Policy& policy) {
  auto grid = fuse_all(d, policy);
  fusion::IntegrationConfig config;
  config.truncation_mm = d.truncation_mm;
  size_t frames = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (size_t s = 0; s < grid.num_blocks(); ++s)
      std::fill_n(grid.block(s), grid.voxels_per_block(), typename Policy::Voxel{});
    state.ResumeTiming();
    for (size_t i = 0; i < d.depth.size(); ++i) fusion::integrate(grid, d.depth[i], d.camera, d.poses[i], config, policy);
    frames += d.depth.size();
    benchmark::DoNotOptimize(grid.block(0));
  }
  set_common_counters(state, d, frames, grid.num_blocks(), sizeof(typename Policy::Voxel));
}

void BM_Integrate_allocated_binfuse_tsdf(benchmark::State& state) {
  reintegrate(state, dataset(state.range(0)), fusion::TsdfPolicy{});
}

void BM_Integrate_allocated_binfuse_psdf(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  const FloatImage sigma(d.camera.height, d.camera.width, 0.3f), pi(d.camera.height, d.camera.width, 0.8f);
  fusion::PsdfConfig psdf;
  psdf.truncation_mm = d.truncation_mm;
  reintegrate(state, d, fusion::PsdfPolicy(psdf, sigma, pi));
}

// Open3D's VoxelBlockGrid as fast as it runs (issue 13 item 6): float mm depth wrapped without a
// copy, GetUniqueBlockCoordinates + Integrate per frame (Open3D's own tutorial loop), OpenMP on
// all cores (Open3D's default), and a hash map created before the timing with room for the
// blocks the data needs (it grows by itself when full). The peer used to be built inside the
// timing with a 400 000-block capacity: Open3D allocates and fills the voxel buffers of the whole
// capacity up front (400 000 x 512 voxels x 8 bytes = 1.6 GB), which took 1.4 s of the 2.1-2.4 s
// that the 50 7-Scenes frames took; BM_Open3dVbgSetting keeps that and the other settings tried.
struct VbgSetting {
  int capacity;
  bool time_construction;
  bool uint16_depth;
  const char* label;
};

double open3d_vbg_frames(benchmark::State& state, const Dataset& d, const VbgSetting& s, size_t& blocks) {
  size_t frames = 0;
  for (auto _ : state) {
    if (!s.time_construction) state.PauseTiming();
    peers::Open3dTsdfConfig c;
    c.voxel_size_mm = d.voxel_mm;
    c.truncation_mm = d.truncation_mm;
    c.block_resolution = 8;
    c.uint16_depth = s.uint16_depth;
    auto grid = std::make_unique<peers::Open3dVoxelBlockGrid>(c, d.camera, s.capacity);
    if (!s.time_construction) state.ResumeTiming();
    for (size_t i = 0; i < d.depth.size(); ++i) grid->integrate(d.depth[i], d.poses[i]);
    frames += d.depth.size();
    blocks = grid->num_blocks();
    state.PauseTiming();
    grid.reset();
    state.ResumeTiming();
  }
  return static_cast<double>(frames);
}

void BM_Integrate_open3d_vbg(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  size_t blocks = 0;
  const VbgSetting s{state.range(0) == 0 ? 8000 : 40000, false, false, ""};
  const auto frames = static_cast<size_t>(open3d_vbg_frames(state, d, s, blocks));
  set_common_counters(state, d, frames, blocks, 8);
}

// 7-Scenes only; range(0) picks the setting.
void BM_Open3dVbgSetting(benchmark::State& state) {
  static const VbgSetting settings[] = {
      {8000, false, false, "float mm depth, 8000-block map built before the timing (the peer above)"},
      {400000, true, false, "the old peer: 400000-block map built inside the timing"},
      {400000, false, false, "400000-block map built before the timing"},
      {8000, true, false, "8000-block map built inside the timing"},
      {1000, true, false, "1000-block map built inside the timing (grows by rehashing)"},
      {8000, false, true, "uint16 mm depth (converted from float in the timing)"},
  };
  const VbgSetting& s = settings[state.range(0)];
  const Dataset& d = seven_scenes();
  size_t blocks = 0;
  const auto frames = static_cast<size_t>(open3d_vbg_frames(state, d, s, blocks));
  set_common_counters(state, d, frames, blocks, 8);
  state.SetLabel(s.label);
}

void BM_Integrate_open3d_scalable(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  size_t frames = 0;
  for (auto _ : state) {
    peers::Open3dTsdfConfig c;
    c.voxel_size_mm = d.voxel_mm;
    c.truncation_mm = d.truncation_mm;
    c.block_resolution = 8;
    peers::Open3dScalableTsdf volume(c, d.camera);
    for (size_t i = 0; i < d.depth.size(); ++i) volume.integrate(d.depth[i], d.poses[i]);
    frames += d.depth.size();
  }
  set_common_counters(state, d, frames, 0, 0);
}

// The touched-block search alone (detail::touched_block_keys, part of BM_Integrate_binfuse_tsdf).
void BM_TouchedBlocks_binfuse(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  fusion::IntegrationConfig config;
  config.truncation_mm = d.truncation_mm;
  size_t frames = 0, keys = 0;
  for (auto _ : state) {
    keys = 0;
    for (size_t i = 0; i < d.depth.size(); ++i) {
      size_t valid = 0;
      keys += fusion::detail::touched_block_keys(d.depth[i], d.camera, d.poses[i], config, d.voxel_mm * 8, valid).size();
    }
    frames += d.depth.size();
  }
  state.SetLabel(d.name);
  state.counters["frames"] = static_cast<double>(frames) / static_cast<double>(state.iterations());
  state.counters["keys_per_frame"] = static_cast<double>(keys) / static_cast<double>(d.depth.size());
}

void BM_Mesh_binfuse_tsdf(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  const auto grid = fuse_all(d, fusion::TsdfPolicy{});
  size_t triangles = 0;
  for (auto _ : state) triangles = fusion::extract_mesh(grid, fusion::TsdfSurface{}).num_triangles();
  state.SetLabel(d.name);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["blocks"] = static_cast<double>(grid.num_blocks());
  state.counters["grid_bytes_per_allocated_voxel"] =
      static_cast<double>(grid.memory_bytes()) / static_cast<double>(grid.num_voxels());
}

void BM_Mesh_open3d_vbg(benchmark::State& state) {
  const Dataset& d = dataset(state.range(0));
  peers::Open3dTsdfConfig c;
  c.voxel_size_mm = d.voxel_mm;
  c.truncation_mm = d.truncation_mm;
  c.block_resolution = 8;
  peers::Open3dVoxelBlockGrid grid(c, d.camera, 8000);
  for (size_t i = 0; i < d.depth.size(); ++i) grid.integrate(d.depth[i], d.poses[i]);
  size_t triangles = 0;
  for (auto _ : state) triangles = grid.extract_mesh().num_triangles();
  state.SetLabel(d.name);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["blocks"] = static_cast<double>(grid.num_blocks());
}

// range(0): 0 = 7scenes, 1 = bin
BENCHMARK(BM_Integrate_binfuse_tsdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Integrate_binfuse_psdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Integrate_allocated_binfuse_tsdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Integrate_allocated_binfuse_psdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Integrate_open3d_vbg)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Open3dVbgSetting)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Integrate_open3d_scalable)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_TouchedBlocks_binfuse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Mesh_binfuse_tsdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
// Open3D 0.16's VoxelBlockGrid::ExtractTriangleMesh aborts on the 0.5 mm bin volume
// ("Internal error: GetVoxelAt returns nullptr", an assertion in VoxelBlockGridImpl.h), so its
// meshing time is measured on 7-Scenes only.
BENCHMARK(BM_Mesh_open3d_vbg)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
