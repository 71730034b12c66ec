// Convergence curve (paper Fig. 8) against the exact SDF of an analytic sphere.
#include "binfuse/eval/convergence.h"

#include <gtest/gtest.h>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"

#include <atomic>
#include <limits>
#include <memory>

namespace binfuse::eval {
namespace {

// A hand-made "fusion" on a 1 mm grid of 8^3 blocks whose voxels carry given signed distances.
class FakeFusion final : public fusion::SceneFusion {
 public:
  FakeFusion() : SceneFusion(grid_config()) {}
  static fusion::MethodConfig grid_config() {
    fusion::MethodConfig c;
    c.grid.voxel_size_mm = 1.0;
    c.grid.block_size = 8;
    return c;
  }
  // Sets the fused SDF of global voxel v (its centre is v + 0.5 mm).
  void set(const fusion::VoxelIndex& v, float sdf) {
    const fusion::BlockIndex b(fusion::floor_div(v.x(), 8), fusion::floor_div(v.y(), 8), fusion::floor_div(v.z(), 8));
    size_t slot = 0;
    while (slot < blocks_.size() && blocks_[slot] != b) ++slot;
    if (slot == blocks_.size()) {
      blocks_.push_back(b);
      sdf_.emplace_back(512, std::numeric_limits<float>::quiet_NaN());
    }
    const fusion::VoxelIndex l = v - b * 8;
    sdf_[slot][static_cast<size_t>((l.z() * 8 + l.y()) * 8 + l.x())] = sdf;
  }
  std::pair<std::string, size_t> integrate(size_t) override { return {"", 0}; }
  std::pair<std::string, size_t> integrate(const fusion::Observation&) override { return {"", 0}; }
  Mesh extract_mesh() const override { return {}; }
  void set_surface_gate(double, double) override {}
  void set_weight_gate(double) override {}
  size_t num_blocks() const override { return blocks_.size(); }
  size_t num_voxels() const override { return 512 * blocks_.size(); }
  void save_volume(const std::filesystem::path&) const override {}
  fusion::BlockIndex block_index(size_t slot) const override { return blocks_[slot]; }
  void observed_sdf(size_t slot, std::span<float> sdf_mm) const override {
    std::copy(sdf_[slot].begin(), sdf_[slot].end(), sdf_mm.begin());
  }

 private:
  std::vector<fusion::BlockIndex> blocks_;
  std::vector<std::vector<float>> sdf_;
};

// Exact SDF of the plane x = 10 mm, counting its calls.
struct PlaneSdf {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  float operator()(const Eigen::Vector3f& p) const {
    ++*calls;
    return p.x() - 10.0f;
  }
};

TEST(Convergence, HandComputedMeanOverTheBandOnly) {
  // Voxel centres at x = 10.5, 11.5, 8.5 (exact SDF +0.5, +1.5, -1.5; fused errors 0.2, 0.4,
  // 0.3), one in a block at negative y, and one outside the band (x = 15.5, exact 5.5 > 2 mm)
  // that must not count. Unobserved voxels (NaN) are never asked for their exact distance.
  FakeFusion f;
  f.set({10, 0, 0}, 0.7f);
  f.set({11, -3, 2}, 1.1f);
  f.set({8, 5, 7}, -1.2f);
  f.set({15, 0, 0}, 0.0f);
  PlaneSdf plane;
  ConvergenceTracker tracker(plane, 2.0, f.config().grid);
  const ConvergencePoint p = tracker.measure(f, 3);
  EXPECT_EQ(p.views, 3u);
  EXPECT_EQ(p.band_voxels, 3u);
  EXPECT_NEAR(p.mean_abs_error_mm, (0.2 + 0.4 + 0.3) / 3.0, 1e-6);
  EXPECT_EQ(plane.calls->load(), 4);
  // A changed fused value is seen; the exact distances are reused, and only the new voxel's is
  // computed.
  f.set({10, 0, 0}, -0.3f);
  f.set({9, 0, 0}, 0.0f);  // exact -0.5, error 0.5
  EXPECT_NEAR(tracker.measure(f, 4).mean_abs_error_mm, (0.8 + 0.4 + 0.3 + 0.5) / 4.0, 1e-6);
  EXPECT_EQ(plane.calls->load(), 5);
  EXPECT_EQ(tracker.curve().size(), 2u);
  EXPECT_THROW(ConvergenceTracker(plane, 0.0, f.config().grid), Error);
}

TEST(Convergence, TrackersSharingAStoreComputeEachExactDistanceOnce) {
  FakeFusion a, b;
  for (int x = 0; x < 20; ++x) a.set({x, 1, 1}, 0.0f);
  for (int x = 5; x < 25; ++x) b.set({x, 1, 1}, 0.0f);
  PlaneSdf plane;
  const auto store = std::make_shared<ExactVoxelDistances>(plane, a.config().grid);
  ConvergenceTracker ta(store, 2.0), tb(store, 2.0);
  // Band voxels: centres 8.5 .. 11.5 (|x + 0.5 - 10| <= 2), errors |exact|: 1.5, 0.5, 0.5, 1.5.
  EXPECT_NEAR(ta.measure(a, 1).mean_abs_error_mm, 1.0, 1e-6);
  EXPECT_NEAR(tb.measure(b, 1).mean_abs_error_mm, 1.0, 1e-6);
  EXPECT_EQ(plane.calls->load(), 25);  // voxels 0 .. 24, each once
  // A volume of another voxel size cannot use the store.
  fusion::GridConfig fine = a.config().grid;
  fine.voxel_size_mm = 0.5;
  ConvergenceTracker tc(std::make_shared<ExactVoxelDistances>(plane, fine), 2.0);
  EXPECT_THROW(tc.measure(a, 1), Error);
}

TEST(Convergence, SameResultOnOneThreadAndOnAll) {
  // Many blocks with errors that do not add up exactly in floating point.
  FakeFusion f;
  for (int z = 0; z < 40; ++z)
    for (int x = 0; x < 40; ++x) f.set({x, 9 + (x * 7 + z * 3) % 3, z}, 0.1f * static_cast<float>((x * 13 + z) % 17) - 0.7f);
  auto sdf = [](const Eigen::Vector3f& p) { return p.y() - 10.0f; };
  double one = 0.0, all = 0.0;
  {
    ThreadLimit limit(1);
    one = ConvergenceTracker(sdf, 1.0, f.config().grid).measure(f, 1).mean_abs_error_mm;
  }
  all = ConvergenceTracker(sdf, 1.0, f.config().grid).measure(f, 1).mean_abs_error_mm;
  EXPECT_GT(one, 0.0);
  EXPECT_EQ(one, all);
}

// Depth frames of an analytic scene seen from a dome of cameras, with Gaussian depth noise.
class AnalyticSequence final : public io::DepthSequence {
 public:
  AnalyticSequence(AnalyticScene scene, int views, double elevation_min_deg, double noise_mm)
      : scene_(std::move(scene)), noise_(noise_mm) {
    camera_.fx = camera_.fy = 300.0;
    camera_.cx = 159.5;
    camera_.cy = 119.5;
    camera_.width = 320;
    camera_.height = 240;
    poses_ = dome_poses(views, {0, 0, 0}, 250.0, elevation_min_deg);
  }
  size_t size() const override { return poses_.size(); }
  const Camera& camera() const override { return camera_; }
  io::DepthFrame load(size_t i) const override {
    DepthRenderConfig c;
    c.noise_std_mm = noise_;
    c.seed = i + 1;
    return {"view_" + std::to_string(i), scene_.render_depth(camera_, poses_[i], c), poses_[i]};
  }
  std::string description() const override { return "analytic scene"; }

 private:
  AnalyticScene scene_;
  Camera camera_;
  std::vector<Pose> poses_;
  double noise_;
};

// Fuses the sequence with TSDF (1 mm voxels, 4 mm truncation) and measures after 1 and all views.
std::vector<ConvergencePoint> tsdf_curve(const AnalyticSequence& sequence, const SignedDistanceFn& exact) {
  fusion::MethodConfig config;
  config.grid.voxel_size_mm = 1.0;
  config.integration.truncation_mm = 4.0;
  fusion::SceneFusionInputs inputs;
  inputs.sequence = &sequence;
  const auto fusion = fusion::make_scene_fusion(config, inputs);
  ConvergenceTracker tracker(exact, 1.0, fusion->config().grid);
  for (size_t k = 0; k < sequence.size(); ++k) {
    fusion->integrate(k);
    if (k == 0 || k + 1 == sequence.size()) tracker.measure(*fusion, k + 1);
  }
  return tracker.curve();
}

TEST(Convergence, HeadOnPlaneErrorFallsLikeTheNoiseAverage) {
  // Near-normal incidence (elevations 80-90 deg): the projective distance is the Euclidean one, so
  // the error of the band voxels is the depth noise averaged over the views: mean |N(0, 0.8)| =
  // 0.64 mm after one view, about 0.64 / sqrt(24) = 0.13 mm after 24.
  AnalyticScene scene;
  scene.add_plane({0, 0, 0}, {0, 0, 1});
  const auto curve = tsdf_curve(AnalyticSequence(scene, 24, 80.0, 0.8),
                                [](const Eigen::Vector3f& p) { return p.z(); });
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_NEAR(curve[0].mean_abs_error_mm, 0.64, 0.12);
  EXPECT_LT(curve[1].mean_abs_error_mm, 0.25);
}

TEST(Convergence, SphereCurveAgainstItsExactSdf) {
  // A sphere seen from all around: more of it is observed, the noise averages out, but the
  // projective distance of oblique rays stays (on average twice the Euclidean one over a visible
  // hemisphere), so the error falls and levels off near half the band (0.5 mm for 1 mm).
  AnalyticScene scene;
  scene.add_sphere({0, 0, 0}, 30.0);
  const auto curve = tsdf_curve(AnalyticSequence(scene, 24, 30.0, 0.8),
                                [](const Eigen::Vector3f& p) { return p.norm() - 30.0f; });
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_GT(curve[1].band_voxels, 2 * curve[0].band_voxels);
  EXPECT_LT(curve[1].mean_abs_error_mm, curve[0].mean_abs_error_mm);
  EXPECT_GT(curve[1].mean_abs_error_mm, 0.3);
  EXPECT_LT(curve[1].mean_abs_error_mm, 1.0);
}

}  // namespace
}  // namespace binfuse::eval
