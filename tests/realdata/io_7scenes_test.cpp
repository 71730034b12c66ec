// The frame manifest on real Kinect data: data/manifests/7scenes-frames-150-199.json over
// ../shared/data/rgbd/7scenes-frames-150-199 (50 frames, 640x480, poses camera-to-world in m).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/frame_manifest.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

const char* kData = "rgbd/7scenes-frames-150-199";
fs::path manifest() { return fs::path(BINFUSE_SOURCE_DIR) / "data/manifests/7scenes-frames-150-199.json"; }

TEST(Realdata7Scenes, ManifestLoadsFiftyFramesInMillimetres) {
  BINFUSE_REQUIRE_SHARED_DATA(kData);
  // The data root is given explicitly, as `--data-root` does.
  ManifestReadOptions options;
  options.data_root = test::shared_data() / kData;
  const FrameManifest m = read_frame_manifest(manifest(), options);
  ASSERT_EQ(m.frames.size(), 50u);
  EXPECT_EQ(m.frames.front().name, "frame-000150");
  EXPECT_EQ(m.frames.back().name, "frame-000199");
  EXPECT_EQ(m.camera.width, 640);
  EXPECT_EQ(m.camera.height, 480);
  EXPECT_EQ(m.camera.fx, 585.0);

  // frame-000150.pose.txt, row 1..3 last column in metres -> mm.
  const Pose p = m.load_pose(0);
  EXPECT_NEAR((p.translation() - Eigen::Vector3d(-912.87065, -343.88667, 759.86093)).norm(), 0, 1e-6);
  // The file's rotations are off orthonormal by ~1.6e-4; binfuse re-orthonormalises them (SVD),
  // which moves entries by up to about that much.
  EXPECT_NEAR(p.linear()(0, 0), 0.70352107, 2e-4);
  EXPECT_NEAR(p.linear()(1, 2), 0.054754097, 2e-4);
  EXPECT_NEAR(p.linear()(2, 0), 0.60605687, 2e-4);
  // Consecutive Kinect frames at 30 Hz move a few mm, never metres.
  for (size_t i = 1; i < m.frames.size(); ++i)
    EXPECT_LT((m.load_pose(i).translation() - m.load_pose(i - 1).translation()).norm(), 100.0) << i;

  // Depth equals the raw PNG value in mm (independent decode), with 0 and 65535 invalid.
  for (size_t i : {size_t{0}, size_t{49}}) {
    const DepthImage d = m.load_depth(i);
    ASSERT_EQ(d.cols, 640);
    ASSERT_EQ(d.rows, 480);
    const cv::Mat raw = cv::imread(m.frames[i].depth_path.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(raw.type(), CV_16UC1);
    size_t valid = 0, invalid_raw = 0;
    for (int r = 0; r < raw.rows; ++r)
      for (int c = 0; c < raw.cols; ++c) {
        const uint16_t v = raw.at<uint16_t>(r, c);
        if (v == 0 || v == 65535 || v > 6000) {
          ++invalid_raw;
          EXPECT_EQ(d(r, c), 0.0f);
        } else {
          ++valid;
          EXPECT_EQ(d(r, c), static_cast<float>(v));
        }
      }
    EXPECT_GT(valid, raw.total() / 2) << "frame " << i;
    EXPECT_EQ(static_cast<size_t>(cv::countNonZero(d)), valid);
  }
}

TEST(Realdata7Scenes, ManifestRootResolvesBesideTheCheckout) {
  // The manifest's own "root" points at ../shared/data beside the checkout.
  BINFUSE_REQUIRE_SHARED_DATA(kData);
  if (!fs::exists(fs::path(BINFUSE_SOURCE_DIR) / "../shared/data" / kData))
    GTEST_SKIP() << "shared data is not beside the checkout";
  const auto seq = open_depth_sequence(manifest());
  ASSERT_EQ(seq->size(), 50u);
  const DepthFrame f = seq->load(10);
  EXPECT_EQ(f.name, "frame-000160");
  EXPECT_EQ(f.depth_mm.cols, 640);
  EXPECT_GT(f.T_world_camera.translation().norm(), 100.0);  // in mm, not m
}

}  // namespace
}  // namespace binfuse::io
