// Push-style observations (issue 14): the array overloads of build_observation give bit-identical
// maps to the ROBI path on a small scene written to disk, and refuse frames that do not fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/io/robi.h"
#include "test_support.h"

namespace binfuse::fusion {
namespace {

// Bit-identical, NaN equal to NaN.
bool same(const FloatImage& a, const FloatImage& b) {
  if (a.size() != b.size()) return false;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      const float x = a(v, u), y = b(v, u);
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
    }
  return true;
}

// A fronto-parallel plane at z = 800 mm seen by the Ensenso rig scaled to 160x128, with a random
// dot pattern on the left image and the right image shifted by the plane's integer shift, so the
// pair is exactly consistent with the depth (the confidence must be high where the window fits).
struct PlaneScene {
  test::TempDir dir;
  StereoRig rig = StereoRig::ensenso_default().scaled(0.125);
  DepthImage depth;
  GrayImage left, right;
  Pose T_world_camera = Pose::Identity();
  io::RobiScene scene;
  int shift = 0;

  PlaneScene() {
    T_world_camera.translation() = Eigen::Vector3d(10.0, -20.0, -800.0);
    T_world_camera.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const int w = rig.left.width, h = rig.left.height;
    // A depth whose shift is an integer: z = f B / (s + offset).
    shift = static_cast<int>(std::lround(rig.shift_from_depth(800.0)));
    const double z = rig.depth_from_shift(shift);
    depth = DepthImage(h, w, static_cast<float>(z));
    for (int u = 0; u < 6; ++u) depth.col(u).setTo(0.0f);  // a strip without depth
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> grey(0, 255);
    const int wide = w + std::abs(shift) + 2;
    std::vector<uint8_t> texture(static_cast<size_t>(wide * h));
    for (auto& t : texture) t = static_cast<uint8_t>(grey(rng));
    left = GrayImage(h, w);
    right = GrayImage(h, w);
    const int off = std::abs(shift) + 1;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        left(v, u) = texture[static_cast<size_t>(v * wide + u + off)];
        right(v, u) = texture[static_cast<size_t>(v * wide + u + shift + off)];  // x_r = x_l - s
      }
    io::RobiWriter writer(dir.path(), "Plane", 1, false);
    writer.write_cameras(rig);
    Pose T_world_right = T_world_camera * Eigen::Translation3d(rig.baseline_mm, 0.0, 0.0);
    writer.write_view("view_0", T_world_camera, T_world_right, depth, left, right, GrayImage(), GrayImage());
    writer.finish();
    scene = io::read_robi_scene(writer.scene_dir());
  }
};

TEST(PushObservation, StereoFrameMatchesTheRobiPathBitForBit) {
  PlaneScene s;
  const stereo::InlierModel model = stereo::InlierModel::builtin_default();
  const Observation robi = build_observation(s.scene, 0, model);

  StereoFrame frame;
  frame.name = "view_0";
  frame.depth_mm = s.scene.load_depth(0);
  frame.T_world_camera = s.scene.views[0].T_world_camera;
  std::tie(frame.left, frame.right) = s.scene.load_pattern_pair(0);
  const Observation pushed = build_observation(frame, s.scene.rig, model);

  EXPECT_EQ(pushed.name, robi.name);
  EXPECT_TRUE(pushed.camera == robi.camera);
  EXPECT_EQ(pushed.T_world_camera.matrix(), robi.T_world_camera.matrix());
  EXPECT_TRUE(same(pushed.depth_mm, robi.depth_mm));
  EXPECT_TRUE(same(pushed.sigma_mm, robi.sigma_mm));
  EXPECT_TRUE(same(pushed.inlier_probability, robi.inlier_probability));
  EXPECT_TRUE(same(pushed.confidence, robi.confidence));

  // Independent truth: the files hold what was written (depth to the PNG's 1/32 mm, the pose to
  // the JSON's digits), and the consistent pattern pair gives high confidence inside the image.
  EXPECT_LT((robi.T_world_camera.matrix() - s.T_world_camera.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(robi.depth_mm(60, 80), s.depth(60, 80), 0.5 * s.rig.depth_unit_mm);
  EXPECT_EQ(robi.depth_mm(60, 2), 0.0f);
  std::vector<float> interior;
  for (int v = 10; v < 118; ++v)
    for (int u = 30; u < 130; ++u) interior.push_back(robi.confidence(v, u));
  std::nth_element(interior.begin(), interior.begin() + static_cast<long>(interior.size() / 2), interior.end());
  EXPECT_GT(interior[interior.size() / 2], 0.9f);
  EXPECT_TRUE(std::isnan(robi.inlier_probability(60, 2)));  // no depth, no probability
}

TEST(PushObservation, ReadyMadeMapsAreKeptAndAMissingSigmaIsComputed) {
  PlaneScene s;
  const Observation robi = build_observation(s.scene, 0, stereo::InlierModel::builtin_default());
  const Observation given = build_observation("f", robi.depth_mm, robi.camera, robi.T_world_camera,
                                              robi.sigma_mm.clone(), robi.inlier_probability.clone());
  EXPECT_TRUE(same(given.sigma_mm, robi.sigma_mm));
  EXPECT_TRUE(same(given.inlier_probability, robi.inlier_probability));
  EXPECT_TRUE(given.confidence.empty());
  const Observation computed = build_observation("f", robi.depth_mm, robi.camera, robi.T_world_camera);
  EXPECT_TRUE(same(computed.sigma_mm, robi.sigma_mm));
  EXPECT_TRUE(computed.inlier_probability.empty());
  // A constant sigma map is passed through unchanged (not recomputed).
  const FloatImage sigma(robi.depth_mm.size(), 0.25f);
  EXPECT_EQ(build_observation("f", robi.depth_mm, robi.camera, robi.T_world_camera, sigma.clone()).sigma_mm(5, 7),
            0.25f);
}

TEST(PushObservation, RefusesFramesThatDoNotFit) {
  PlaneScene s;
  const stereo::InlierModel model = stereo::InlierModel::builtin_default();
  StereoFrame frame{"bad", s.depth, s.T_world_camera, s.left, s.right};
  EXPECT_NO_THROW(build_observation(frame, s.rig, model));
  StereoFrame small = frame;
  small.right = GrayImage(10, 10, uint8_t{0});
  EXPECT_THROW(build_observation(small, s.rig, model), Error);
  StereoFrame scaled = frame;
  scaled.T_world_camera.linear() *= 2.0;
  EXPECT_THROW(build_observation(scaled, s.rig, model), Error);
  StereoFrame nan_pose = frame;
  nan_pose.T_world_camera.translation().x() = std::nan("");
  EXPECT_THROW(build_observation(nan_pose, s.rig, model), Error);
  StereoFrame wrong_depth = frame;
  wrong_depth.depth_mm = DepthImage(64, 80, 500.0f);
  EXPECT_THROW(build_observation(wrong_depth, s.rig, model), Error);

  const Camera& cam = s.rig.left;
  EXPECT_THROW(build_observation("f", DepthImage(10, 10, 500.0f), cam, Pose::Identity()), Error);
  EXPECT_THROW(build_observation("f", s.depth, cam, Pose::Identity(), FloatImage(10, 10, 0.1f)), Error);
  EXPECT_THROW(build_observation("f", s.depth, cam, Pose::Identity(), FloatImage(), FloatImage(s.depth.size(), 1.5f)),
               Error);
  EXPECT_THROW(build_observation("f", s.depth, cam, Pose::Identity(), FloatImage(s.depth.size(), -1.0f)), Error);
  try {
    build_observation("frame 3", DepthImage(10, 10, 500.0f), cam, Pose::Identity());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "frame 3");
  }
}

}  // namespace
}  // namespace binfuse::fusion
