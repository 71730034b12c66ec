// Convergence curve (paper Fig. 8) against the exact SDF of an analytic sphere.
#include "binfuse/eval/convergence.h"

#include <gtest/gtest.h>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"

namespace binfuse::eval {
namespace {

// A hand-made "fusion" whose voxels carry the exact SDF plus a known error.
class FakeFusion final : public fusion::SceneFusion {
 public:
  struct Voxel {
    Eigen::Vector3f centre;
    float sdf;
  };
  explicit FakeFusion(std::vector<Voxel> voxels) : SceneFusion(fusion::MethodConfig{}), voxels_(std::move(voxels)) {}
  std::pair<std::string, size_t> integrate(size_t) override { return {"", 0}; }
  std::pair<std::string, size_t> integrate(const fusion::Observation&) override { return {"", 0}; }
  Mesh extract_mesh() const override { return {}; }
  void set_surface_gate(double, double) override {}
  void set_weight_gate(double) override {}
  size_t num_blocks() const override { return 1; }
  size_t num_voxels() const override { return voxels_.size(); }
  void save_volume(const std::filesystem::path&) const override {}
  void visit_observed(const std::function<void(uint32_t, uint32_t, const Eigen::Vector3f&, float)>& fn) const override {
    for (size_t i = 0; i < voxels_.size(); ++i) fn(0, static_cast<uint32_t>(i), voxels_[i].centre, voxels_[i].sdf);
  }
  std::vector<Voxel> voxels_;
};

float sphere_sdf(const Eigen::Vector3f& p) { return p.norm() - 10.0f; }

TEST(Convergence, HandComputedMeanOverTheBandOnly) {
  // Three voxels in the band (exact SDF 0, +1, -1.5 with errors 0.2, 0.4, 0.3) and one outside
  // (exact 5 mm, band 2 mm) that must not count.
  FakeFusion f({{{10, 0, 0}, 0.2f}, {{0, 11, 0}, 1.4f}, {{0, 0, 8.5f}, -1.2f}, {{15, 0, 0}, 0.0f}});
  ConvergenceTracker tracker(sphere_sdf, 2.0);
  const ConvergencePoint p = tracker.measure(f, 3);
  EXPECT_EQ(p.views, 3u);
  EXPECT_EQ(p.band_voxels, 3u);
  EXPECT_NEAR(p.mean_abs_error_mm, (0.2 + 0.4 + 0.3) / 3.0, 1e-6);
  // The cache keys voxels by slot and index: a changed fused value is seen, the exact one reused.
  f.voxels_[0].sdf = -0.8f;
  EXPECT_NEAR(tracker.measure(f, 4).mean_abs_error_mm, (0.8 + 0.4 + 0.3) / 3.0, 1e-6);
  EXPECT_EQ(tracker.curve().size(), 2u);
  EXPECT_THROW(ConvergenceTracker(sphere_sdf, 0.0), Error);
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
  ConvergenceTracker tracker(exact, 1.0);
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
