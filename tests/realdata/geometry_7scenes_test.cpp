// Geometric sigma on real structured-light depth (Kinect v1, Microsoft 7-Scenes, read here with
// OpenCV directly): every pixel with depth gets a finite sigma >= the floor or 0, never NaN; depth
// edges (flying pixels) get larger sigma than smooth surfaces; near surfaces show the sensor's
// noise. Known limitation, printed here and described in docs/geometric-uncertainty.md: Kinect
// depth is quantised (1/8 px of disparity, f b = 585 px x 75 mm: a 15 mm step at 2.3 m against a
// 4 mm pixel footprint), so beyond ~2 m the 24 nearest neighbours in 3D all lie on one depth
// terrace, which is a perfect plane: sigma falls to the floor there.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/geometry/geometric_uncertainty.h"
#include "test_support.h"

namespace binfuse::geometry {
namespace {

const char* kData = "rgbd/7scenes-frames-150-199";

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Realdata7ScenesSigma, FlagsDepthEdgesAndStaysFinite) {
  BINFUSE_REQUIRE_SHARED_DATA(kData);
  Camera cam;
  cam.fx = cam.fy = 585.0;
  cam.cx = 320.0;
  cam.cy = 240.0;
  cam.width = 640;
  cam.height = 480;
  for (const char* frame : {"frame-000150", "frame-000175", "frame-000199"}) {
    const cv::Mat raw = cv::imread((test::shared_data() / kData / (std::string(frame) + ".depth.png")).string(),
                                   cv::IMREAD_UNCHANGED);
    ASSERT_EQ(raw.type(), CV_16UC1) << frame;
    DepthImage depth(raw.rows, raw.cols, 0.0f);
    for (int y = 0; y < raw.rows; ++y)
      for (int x = 0; x < raw.cols; ++x) {
        const uint16_t v = raw.at<uint16_t>(y, x);
        if (v != 0 && v != 65535) depth(y, x) = static_cast<float>(v);  // mm
      }
    const auto r = geometric_uncertainty(depth, cam);
    ASSERT_TRUE(cv::checkRange(r.sigma_mm, true, nullptr, 0.0, 1e6));
    EXPECT_GT(r.stats.estimated, 0.95 * static_cast<double>(r.stats.points)) << frame;
    // Smooth pixels (no neighbour within 3x3 more than 30 mm away) by depth, and edge pixels.
    std::vector<std::pair<float, float>> smooth;  // (z, sigma)
    std::vector<double> edge_sigma, smooth_sigma;
    for (int y = 1; y < depth.rows - 1; ++y)
      for (int x = 1; x < depth.cols - 1; ++x) {
        const float z = depth(y, x), s = r.sigma_mm(y, x);
        if (!(z > 0)) {
          EXPECT_EQ(s, 0.0f);
          continue;
        }
        if (!(s > 0)) continue;
        EXPECT_GE(s, 0.05f);
        float jump = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (depth(y + dy, x + dx) > 0) jump = std::max(jump, std::abs(depth(y + dy, x + dx) - z));
        if (jump > 30.0f) {
          edge_sigma.push_back(s);
        } else {
          smooth.emplace_back(z, s);
          smooth_sigma.push_back(s);
        }
      }
    std::sort(smooth.begin(), smooth.end());
    const size_t third = smooth.size() / 3;
    std::vector<double> near_s, far_s;
    double near_z = 0, far_z = 0;
    for (size_t i = 0; i < third; ++i) {
      near_s.push_back(smooth[i].second);
      near_z += smooth[i].first / static_cast<double>(third);
      far_s.push_back(smooth[smooth.size() - 1 - i].second);
      far_z += smooth[smooth.size() - 1 - i].first / static_cast<double>(third);
    }
    const double ratio = median(far_s) / median(near_s), z_ratio = far_z / near_z;
    std::cout << frame << ": near z " << near_z << " mm sigma " << median(near_s) << ", far z " << far_z
              << " mm sigma " << median(far_s) << " (ratio " << ratio << ", z^2 ratio " << z_ratio * z_ratio
              << "); edges " << edge_sigma.size() << " median sigma " << median(edge_sigma) << " vs smooth "
              << median(smooth_sigma) << "\n";
    (void)ratio;
    EXPECT_GT(median(near_s), 0.5) << frame;  // ~1.2-1.7 mm at 1.3-1.5 m
    EXPECT_GT(median(edge_sigma), 1.5 * median(smooth_sigma)) << frame;
    EXPECT_GT(median(edge_sigma), 1.5) << frame;
  }
}

}  // namespace
}  // namespace binfuse::geometry
