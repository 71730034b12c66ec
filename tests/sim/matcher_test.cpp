#include "binfuse/sim/matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"
#include "binfuse/sim/renderer.h"

namespace binfuse::sim {
namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

GrayImage random_texture(int w, int h, uint32_t seed) {
  GrayImage img(h, w);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(y, x) = static_cast<uint8_t>(dist(rng));
  GrayImage blurred;
  cv::GaussianBlur(img, blurred, cv::Size(0, 0), 0.8);
  return blurred;
}

TEST(Matcher, RecoversIntegerShiftsOfEitherSign) {
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const GrayImage left = random_texture(320, 256, 1);
  for (int shift : {-37, 12}) {
    // right(x_l - s) = left(x_l)
    GrayImage right(left.size(), uint8_t{0});
    for (int y = 0; y < left.rows; ++y)
      for (int x = 0; x < left.cols; ++x)
        if (x - shift >= 0 && x - shift < left.cols) right(y, x - shift) = left(y, x);
    FloatImage s;
    match_depth(left, right, rig, {shift - 20, shift + 25}, MatcherConfig{}, &s);
    std::vector<double> err;
    for (int y = 10; y < s.rows - 10; ++y)
      for (int x = 40; x < s.cols - 40; ++x)
        if (std::isfinite(s(y, x))) err.push_back(std::abs(s(y, x) - static_cast<double>(shift)));
    EXPECT_GT(err.size(), 0.8 * 236 * 240) << shift;
    EXPECT_LT(median(err), 0.05) << shift;
  }
}

TEST(Matcher, MatteTexturedPlaneAt450mmFullScaleIsBelow0p2mm) {
  // Full-scale intrinsics, rendered on a crop of the image (same pixel size, less time): the
  // bin floor (matte) seen from 450 mm, slightly tilted so shifts vary over the picture. The right
  // crop starts 113 px further right, where the floor appears in the right image (this changes
  // cx_r - cx_l, not the pixel geometry).
  StereoRig rig = StereoRig::ensenso_default();
  const int w = 480, h = 240, x0 = 379 - w / 2, y0 = 509 - h / 2, x0_right = x0 + 113;
  rig.left.cx -= x0, rig.right.cx -= x0_right;
  for (Camera* c : {&rig.left, &rig.right}) c->cy -= y0, c->width = w, c->height = h;
  SimScene scene;
  const RayScene rays(scene);
  const Pose pose = look_at({-20, -30, 450}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  const ViewImages v = render_view(rays, rig, pose, RenderConfig{}, 11);
  const ShiftRange range = shift_range_for_bin(rig, pose, scene.bin);
  const DepthImage raw = match_depth(v.pattern_left, v.pattern_right, rig, range, MatcherConfig{});
  std::vector<double> err;
  int floor_px = 0;
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      // Floor pixels by geometry: the exact surface point lies on z = 0.
      const double z = v.exact_depth(y, x);
      if (z <= 0) continue;
      const Eigen::Vector3d p = pose * rig.left.backproject(x, y, z);
      if (std::abs(p.z()) > 0.01) continue;
      ++floor_px;
      if (raw(y, x) > 0) err.push_back(std::abs(raw(y, x) - z));
    }
  ASSERT_GT(floor_px, 0.9 * w * h);
  EXPECT_GT(static_cast<double>(err.size()), 0.9 * floor_px);  // nearly complete
  EXPECT_LT(median(err), 0.2);
  EXPECT_NEAR(v.exact_depth(h / 2, w / 2), 450.0, 30.0);
}

// Independent truth for refine_shifts: the Gauss-Newton step summed sample by sample over the
// linearly interpolated right window (the matcher's implementation before the integer window sums).
void refine_sample_by_sample(const GrayImage& left, const GrayImage& right, const MatcherConfig& config,
                             FloatImage& shift) {
  const int r = config.refine_window_px / 2;
  const int w = left.cols, h = left.rows;
  const FloatImage shift_in = shift.clone();
  for (int y = r; y < h - r; ++y)
    for (int x = r; x < w - r; ++x) {
      const float s0 = shift_in(y, x);
      if (!std::isfinite(s0)) continue;
      double s = s0;
      bool ok = true;
      for (int it = 0; it < config.refine_iterations && ok; ++it) {
        std::vector<double> ll, rr, gg;
        for (int j = -r; j <= r && ok; ++j)
          for (int i = -r; i <= r; ++i) {
            const double xr = x + i - s;
            const int x0 = static_cast<int>(std::floor(xr));
            if (x0 < 0 || x0 + 1 >= w) { ok = false; break; }
            const double f = xr - x0;
            ll.push_back(left(y + j, x + i));
            rr.push_back((1 - f) * right(y + j, x0) + f * right(y + j, x0 + 1));
            gg.push_back(static_cast<double>(right(y + j, x0 + 1)) - right(y + j, x0));
          }
        if (!ok) break;
        const double k = static_cast<double>(ll.size());
        double ml = 0, mr = 0, mg = 0;
        for (size_t q = 0; q < ll.size(); ++q) ml += ll[q] / k, mr += rr[q] / k, mg += gg[q] / k;
        double num = 0, den = 0;
        for (size_t q = 0; q < ll.size(); ++q) {
          const double e = (ll[q] - ml) - (rr[q] - mr), g = gg[q] - mg;
          num += e * g, den += g * g;
        }
        if (den < 1e-6) { ok = false; break; }
        s -= num / den;
        if (std::abs(s - s0) > config.refine_max_step_px) ok = false;
      }
      if (ok) shift(y, x) = static_cast<float>(s);
    }
}

TEST(Matcher, RefinementEqualsTheSampleBySampleGaussNewtonStep) {
  // A rendered pair (matte floor, a chrome and a matte box: textured, dark and saturated windows)
  // and SGBM's own shifts as the start.
  SimScene scene;
  scene.parts.push_back(part_from_mesh("chrome_box", make_box({60, 40, 25}), material_preset("chrome")));
  scene.parts.push_back(part_from_mesh("matte_box", make_box({40, 40, 15}), material_preset("matte")));
  for (int k = 0; k < 2; ++k) {
    SceneObject o;
    o.part = k;
    o.T_world_object = Pose::Identity();
    o.T_world_object.translation() = Eigen::Vector3d(k == 0 ? -40 : 45, 10, k == 0 ? 12.5 : 7.5);
    scene.objects.push_back(o);
  }
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const Pose pose = look_at({-30, -120, 420}, {0, 0, 10}, Eigen::Vector3d::UnitZ());
  const ViewImages v = render_view(rays, rig, pose, RenderConfig{}, 5);
  MatcherConfig unrefined;
  unrefined.refine_iterations = 0;
  unrefined.min_texture_dn = 0.0;
  FloatImage start;
  match_depth(v.pattern_left, v.pattern_right, rig, shift_range_for_bin(rig, pose, scene.bin), unrefined, &start);
  const MatcherConfig config;
  FloatImage fast = start.clone(), truth = start.clone();
  refine_shifts(v.pattern_left, v.pattern_right, config, fast);
  refine_sample_by_sample(v.pattern_left, v.pattern_right, config, truth);
  int refined = 0, compared = 0;
  double max_diff = 0;
  for (int y = 0; y < start.rows; ++y)
    for (int x = 0; x < start.cols; ++x) {
      if (!std::isfinite(start(y, x))) continue;
      ++compared;
      refined += truth(y, x) != start(y, x) ? 1 : 0;
      max_diff = std::max(max_diff, std::abs(static_cast<double>(fast(y, x)) - truth(y, x)));
    }
  ASSERT_GT(compared, 20000);
  EXPECT_GT(refined, compared / 2);  // most pixels get a step (the test compares steps, not starts)
  // Same step up to rounding: a float's last bit at shifts of about 100 px is 8e-6 px.
  EXPECT_LT(max_diff, 1e-4);
}

// The texture test as match_depth computed it before the integer box sums: float moments from
// cv::boxFilter (default border).
cv::Mat_<uint8_t> textureless_by_box_filter(const GrayImage& left, int window, double min_texture_dn) {
  cv::Mat_<float> l, mean, mean_sq;
  left.convertTo(l, CV_32F);
  cv::boxFilter(l, mean, CV_32F, cv::Size(window, window));
  cv::boxFilter(l.mul(l), mean_sq, CV_32F, cv::Size(window, window));
  const auto min_var = static_cast<float>(min_texture_dn * min_texture_dn);
  cv::Mat_<uint8_t> mask(left.size(), uint8_t{0});
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      if (mean_sq(y, x) - mean(y, x) * mean(y, x) < min_var) mask(y, x) = 255;
  return mask;
}

TEST(Matcher, BoxSumsAndTextureTestEqualTheFloatBoxFilter) {
  // Window sums by brute force (reflected borders) and the texture mask against cv::boxFilter's
  // moments, on noise, on near-flat patches (variances at the threshold) and on tiny images.
  std::mt19937 rng(3);
  for (const auto& [w, h, window] : {std::tuple{97, 61, 7}, std::tuple{40, 33, 5}, std::tuple{6, 5, 7},
                                      std::tuple{1, 9, 3}, std::tuple{64, 48, 15}}) {
    GrayImage img(h, w);
    std::uniform_int_distribution<int> base(0, 255), small(-2, 2);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img(y, x) = static_cast<uint8_t>(x < w / 2 ? base(rng) : std::clamp(120 + small(rng), 0, 255));
    const BoxSums sums = box_sums(img, window);
    const int r = window / 2;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        int64_t a = 0, b = 0;
        for (int j = -r; j <= r; ++j)
          for (int i = -r; i <= r; ++i) {
            const int v = img(cv::borderInterpolate(y + j, h, cv::BORDER_REFLECT_101),
                              cv::borderInterpolate(x + i, w, cv::BORDER_REFLECT_101));
            a += v, b += v * v;
          }
        ASSERT_EQ(sums.sum(y, x), a) << w << "x" << h << " at " << x << "," << y;
        ASSERT_EQ(sums.sum_sq(y, x), b) << w << "x" << h << " at " << x << "," << y;
      }
    for (double min_dn : {0.5, 1.0, 1.3, 3.0, 40.0}) {
      const cv::Mat_<uint8_t> fast = textureless_mask(sums, window, min_dn);
      const cv::Mat_<uint8_t> truth = textureless_by_box_filter(img, window, min_dn);
      EXPECT_EQ(cv::countNonZero(fast != truth), 0) << w << "x" << h << " window " << window << " dn " << min_dn;
    }
  }
}

TEST(Matcher, TextureTestOnARenderedPairEqualsTheFloatBoxFilter) {
  // Rendered images: dark mirror surfaces and saturated highlights, where the test decides.
  SimScene scene;
  scene.parts.push_back(part_from_mesh("chrome_box", make_box({60, 40, 25}), material_preset("chrome")));
  SceneObject o;
  o.part = 0;
  o.T_world_object = Pose::Identity();
  o.T_world_object.translation() = Eigen::Vector3d(0, 10, 12.5);
  scene.objects.push_back(o);
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const ViewImages v = render_view(rays, rig, look_at({-30, -120, 420}, {0, 0, 10}, Eigen::Vector3d::UnitZ()),
                                   RenderConfig{}, 5);
  const MatcherConfig c;
  for (const GrayImage* img : {&v.pattern_left, &v.stereo_left}) {
    const cv::Mat_<uint8_t> fast = textureless_mask(box_sums(*img, c.refine_window_px), c.refine_window_px, c.min_texture_dn);
    const cv::Mat_<uint8_t> truth = textureless_by_box_filter(*img, c.refine_window_px, c.min_texture_dn);
    EXPECT_GT(cv::countNonZero(truth), 0);
    EXPECT_EQ(cv::countNonZero(fast != truth), 0);
  }
}

TEST(Matcher, ResultsDoNotDependOnEarlierCallsOfTheSameThread) {
  // The matcher object (and its work buffer) is kept per thread: a call after calls on other image
  // sizes and shift ranges gives the same depth as the first call.
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const GrayImage left = random_texture(320, 256, 7), right = random_texture(320, 256, 8);
  GrayImage shifted(left.size(), uint8_t{0});
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x + 9 < left.cols; ++x) shifted(y, x) = left(y, x + 9);
  const DepthImage first = match_depth(left, shifted, rig, {-20, 40}, MatcherConfig{});
  match_depth(random_texture(480, 300, 9), random_texture(480, 300, 10), rig, {-60, 100}, MatcherConfig{});
  match_depth(left, right, rig, {0, 15}, MatcherConfig{});
  const DepthImage again = match_depth(left, shifted, rig, {-20, 40}, MatcherConfig{});
  EXPECT_GT(cv::countNonZero(first > 0), 10000);
  EXPECT_EQ(cv::norm(first, again, cv::NORM_INF), 0.0);
}

TEST(Matcher, BadInputIsAClearError) {
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const GrayImage a = random_texture(64, 48, 2), b = random_texture(32, 48, 3);
  EXPECT_THROW(match_depth(a, b, rig, {0, 16}, MatcherConfig{}), Error);
  MatcherConfig bad;
  bad.mode = "fast";
  EXPECT_THROW(match_depth(a, a, rig, {0, 16}, bad), Error);
  EXPECT_THROW(match_depth(a, a, rig, {10, 0}, MatcherConfig{}), Error);
  EXPECT_THROW(shift_range_for_depths(rig, -1, 10), Error);
}

}  // namespace
}  // namespace binfuse::sim
