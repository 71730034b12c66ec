#include "binfuse/sim/matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "binfuse/core/error.h"
#include "binfuse/sim/image_pool.h"

namespace binfuse::sim {

void MatcherConfig::validate() const {
  require(mode == "sgbm" || mode == "hh" || mode == "3way", "unknown matcher mode '" + mode + "'",
          "matcher mode", "use sgbm, hh or 3way");
  require(block_size_px >= 1 && block_size_px % 2 == 1, "block size must be odd and >= 1",
          "block_size_px", "use for example 5");
  require(p1_per_pixel > 0 && p2_per_pixel > p1_per_pixel, "need 0 < P1 < P2", "p1/p2_per_pixel",
          "use for example 8 and 32");
  require(refine_iterations >= 0 && refine_window_px >= 1 && refine_window_px <= 15 &&
              refine_window_px % 2 == 1 &&
              refine_max_step_px > 0.0,
          "refinement needs iterations >= 0, an odd window and a positive step limit", "refine_*",
          "use 3 iterations, an odd window up to 15 (7), step 1");
  require(uniqueness_percent >= 0 && lr_max_diff_px >= 0 && speckle_window_px >= 0 &&
              speckle_range_px >= 0 && prefilter_cap > 0 && min_texture_dn >= 0.0,
          "matcher filter settings must be non-negative", "matcher", "use the documented defaults");
}

ShiftRange shift_range_for_depths(const StereoRig& rig, double z_min_mm, double z_max_mm) {
  require(z_min_mm > 0.0 && z_max_mm >= z_min_mm, "depth range must satisfy 0 < min <= max",
          "depth range", "check the view's working volume");
  // Shift decreases with depth.
  return {static_cast<int>(std::floor(rig.shift_from_depth(z_max_mm))) - 1,
          static_cast<int>(std::ceil(rig.shift_from_depth(z_min_mm))) + 1};
}

ShiftRange shift_range_for_bin(const StereoRig& rig, const Pose& T_world_left, const BinConfig& bin,
                               double rim_margin_mm) {
  const double hx = bin.inner_length_mm / 2 + bin.wall_mm, hy = bin.inner_width_mm / 2 + bin.wall_mm;
  const Pose T_left_world = T_world_left.inverse();
  double z_min = std::numeric_limits<double>::max(), z_max = 0.0;
  for (double x : {-hx, hx})
    for (double y : {-hy, hy})
      for (double z : {0.0, bin.inner_height_mm + rim_margin_mm}) {
        const double depth = (T_left_world * Eigen::Vector3d(x, y, z)).z();
        z_min = std::min(z_min, depth);
        z_max = std::max(z_max, depth);
      }
  require(z_min > 1.0, "the bin is not in front of the camera", "view pose",
          "point the camera at the bin");
  return shift_range_for_depths(rig, z_min, z_max);
}

namespace {

// Integer sums over the (2r+1)^2 window of left pixels L (first column lx) and the right pixels
// A = right(x0 + i), B = right(x0 + i + 1) beside them.
struct WindowSums {
  int64_t a = 0, b = 0, la = 0, lb = 0, aa = 0, bb = 0, ab = 0;
};

WindowSums window_sums_scalar(const GrayImage& left, const GrayImage& right, int y, int r, int lx, int x0) {
  const int n = 2 * r + 1;
  WindowSums s;
  for (int j = -r; j <= r; ++j) {
    const uint8_t* lrow = left[y + j] + lx;
    const uint8_t* rrow = right[y + j] + x0;
    for (int i = 0; i < n; ++i) {
      const int64_t l = lrow[i], av = rrow[i], bv = rrow[i + 1];
      s.a += av, s.b += bv, s.la += l * av, s.lb += l * bv, s.aa += av * av, s.bb += bv * bv, s.ab += av * bv;
    }
  }
  return s;
}

#ifdef __SSE2__
int64_t horizontal_sum(__m128i v) {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0x4E));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0xB1));
  return _mm_cvtsi128_si32(v);
}

// The same sums, eight columns at a time (windows up to 8 wide; integer arithmetic, so equal to
// the scalar sums). Reads 8 bytes from lx and 9 from x0 in every row.
WindowSums window_sums_sse2(const GrayImage& left, const GrayImage& right, int y, int r, int lx, int x0) {
  const int n = 2 * r + 1;
  alignas(16) int16_t lanes[8];
  for (int i = 0; i < 8; ++i) lanes[i] = static_cast<int16_t>(i < n ? -1 : 0);
  const __m128i mask = _mm_load_si128(reinterpret_cast<const __m128i*>(lanes));
  const __m128i zero = _mm_setzero_si128(), ones = _mm_set1_epi16(1);
  __m128i a = zero, b = zero, la = zero, lb = zero, aa = zero, bb = zero, ab = zero;
  const auto load = [&](const uint8_t* p) {
    return _mm_and_si128(_mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero), mask);
  };
  for (int j = -r; j <= r; ++j) {
    const __m128i lv = load(left[y + j] + lx), av = load(right[y + j] + x0), bv = load(right[y + j] + x0 + 1);
    a = _mm_add_epi32(a, _mm_madd_epi16(av, ones));
    b = _mm_add_epi32(b, _mm_madd_epi16(bv, ones));
    la = _mm_add_epi32(la, _mm_madd_epi16(lv, av));
    lb = _mm_add_epi32(lb, _mm_madd_epi16(lv, bv));
    aa = _mm_add_epi32(aa, _mm_madd_epi16(av, av));
    bb = _mm_add_epi32(bb, _mm_madd_epi16(bv, bv));
    ab = _mm_add_epi32(ab, _mm_madd_epi16(av, bv));
  }
  WindowSums s;
  s.a = horizontal_sum(a), s.b = horizontal_sum(b), s.la = horizontal_sum(la), s.lb = horizontal_sum(lb);
  s.aa = horizontal_sum(aa), s.bb = horizontal_sum(bb), s.ab = horizontal_sum(ab);
  return s;
}
#endif

WindowSums window_sums(const GrayImage& left, const GrayImage& right, int y, int r, int lx, int x0) {
#ifdef __SSE2__
  if (r <= 3 && lx + 8 <= left.cols && x0 + 9 <= right.cols) return window_sums_sse2(left, right, y, r, lx, x0);
#endif
  return window_sums_scalar(left, right, y, r, lx, x0);
}

}  // namespace

namespace {

// The refinement of refine_shifts with the left window sums given (BoxSums::sum of the refine
// window; only interior pixels are refined, whose windows need no border).
void refine_with_sums(const GrayImage& left, const GrayImage& right, const MatcherConfig& config,
                      const cv::Mat_<int32_t>& left_sums, FloatImage& shift) {
  if (config.refine_iterations == 0) return;
  const int n = config.refine_window_px, r = n / 2;
  const int64_t k = static_cast<int64_t>(n) * n;
  const int w = left.cols, h = left.rows;
  // For a shift s every window sample x + i - s has the same fraction f (i is an integer), so the
  // linearly interpolated right sample is (1 - f) A_q + f B_q with A_q, B_q two neighbouring right
  // grey values at a common integer offset, and the gradient is B_q - A_q. The zero-mean SSD's
  // Gauss-Newton step then needs only integer window sums (sum A, sum B, sum L A, sum L B, sum A^2,
  // sum B^2, sum A B), exact in any order, and a few floating-point operations per step:
  //   k num = N0 + f N1,  k den = k sum (B - A)^2 - (sum (B - A))^2   (k = window pixels).
  // The same step as summing the interpolated window sample by sample, but one integer pass per
  // step instead of two floating-point ones (the matcher's largest cost before). A pixel's step
  // reads and writes only its own shift, so the image is refined in place.
  tbb::parallel_for(r, h - r, [&](int y) {
    for (int x = r; x < w - r; ++x) {
      const float s0 = shift(y, x);
      if (!std::isfinite(s0)) continue;
      const int64_t sum_l = left_sums(y, x);
      double s = s0;
      bool ok = true;
      // The sums depend only on the integer offset x0, which a step rarely changes: kept.
      int x0_sums = -1;
      int64_t n0 = 0, n1 = 0, den_k = 0;
      for (int it = 0; it < config.refine_iterations && ok; ++it) {
        const double first = (x - r) - s;  // right position of the window's first sample
        const double x0f = std::floor(first);
        // Every sample needs both neighbours inside the image: x0 >= 0 and x0 + n < w.
        if (x0f < 0.0 || x0f + n >= w) { ok = false; break; }
        const int x0 = static_cast<int>(x0f);
        const double f = first - x0f;
        if (x0 != x0_sums) {
          x0_sums = x0;
          const WindowSums ws = window_sums(left, right, y, r, x - r, x0);
          const int64_t sg = ws.b - ws.a;                      // sum of gradients
          den_k = k * (ws.bb - 2 * ws.ab + ws.aa) - sg * sg;  // >= 0 (Cauchy-Schwarz)
          n0 = k * ((ws.lb - ws.la) - (ws.ab - ws.aa)) - sg * (sum_l - ws.a);
          n1 = sg * sg - k * ((ws.bb - ws.ab) - (ws.ab - ws.aa));
        }
        if (den_k == 0) { ok = false; break; }  // flat gradient: no step
        s -= (static_cast<double>(n0) + f * static_cast<double>(n1)) / static_cast<double>(den_k);
        if (std::abs(s - s0) > config.refine_max_step_px) ok = false;
      }
      if (ok) shift(y, x) = static_cast<float>(s);
    }
  });
}

// Index of every sample of a window sliding over [0, len): entry k is position k - r reflected
// into the range as BORDER_REFLECT_101 does (cv::borderInterpolate).
std::vector<int> reflected_positions(int len, int r) {
  std::vector<int> p(static_cast<size_t>(len + 2 * r));
  for (int k = 0; k < len + 2 * r; ++k) p[static_cast<size_t>(k)] = cv::borderInterpolate(k - r, len, cv::BORDER_REFLECT_101);
  return p;
}

// cv::boxFilter of integer-valued floats sums them exactly in double and scales the sum by
// 1 / window^2 in double before rounding to float; the variance test is then done in float. The
// same decision from the exact integer sums.
class TextureTest {
 public:
  TextureTest(int window, double min_texture_dn)
      : scale_(1.0 / (window * window)), min_var_(static_cast<float>(min_texture_dn * min_texture_dn)) {}
  bool flat(int32_t sum, int32_t sum_sq) const {
    const auto mean = static_cast<float>(sum * scale_), mean_sq = static_cast<float>(sum_sq * scale_);
    return mean_sq - mean * mean < min_var_;
  }

 private:
  double scale_;
  float min_var_;
};

// SGBM's sub-pixel shifts (NaN = none) of the pair; see the header for the padding and offset.
void sgbm_shifts(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                 const MatcherConfig& config, FloatImage& shift) {
  const int offset = range.min_shift;
  const int n = ((range.max_shift - range.min_shift + 1 + 15) / 16) * 16;
  const int w = left.cols, h = left.rows;
  // Per-thread inputs and output of StereoSGBM, kept between calls (no allocation and page faults
  // per view when the size repeats). Only used before this function returns, and nothing in it
  // waits on TBB tasks of this arena, so a task run by this thread meanwhile cannot reuse them.
  thread_local GrayImage left_pad, right_pad;
  thread_local cv::Mat disparity;
  // left_pad(X) = left(X - n); right_pad(X) = right(X - n - offset): SGBM's d at X = x_l + n
  // compares right(x_l - d - offset), i.e. shift s = d + offset.
  left_pad.create(h, w + n);
  right_pad.create(h, w + n);
  left_pad = uint8_t{0};
  right_pad = uint8_t{0};
  left.copyTo(left_pad(cv::Rect(n, 0, w, h)));
  const int dst0 = std::max(0, n + offset), src0 = dst0 - n - offset;
  const int span = std::min(w + n - dst0, w - src0);
  if (span > 0) right(cv::Rect(src0, 0, span, h)).copyTo(right_pad(cv::Rect(dst0, 0, span, h)));

  const int bs = config.block_size_px;
  int mode = cv::StereoSGBM::MODE_SGBM;
  if (config.mode == "hh") mode = cv::StereoSGBM::MODE_HH;
  if (config.mode == "3way") mode = cv::StereoSGBM::MODE_SGBM_3WAY;
  // One matcher object per thread, reconfigured per call: StereoSGBM keeps its work buffer (tens of
  // MB at full scale) between calls instead of allocating and page-faulting it in every view.
  thread_local cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create();
  sgbm->setMinDisparity(0);
  sgbm->setNumDisparities(n);
  sgbm->setBlockSize(bs);
  sgbm->setP1(config.p1_per_pixel * bs * bs);
  sgbm->setP2(config.p2_per_pixel * bs * bs);
  sgbm->setDisp12MaxDiff(config.lr_max_diff_px);
  sgbm->setPreFilterCap(config.prefilter_cap);
  sgbm->setUniquenessRatio(config.uniqueness_percent);
  sgbm->setSpeckleWindowSize(config.speckle_window_px);
  sgbm->setSpeckleRange(config.speckle_range_px);
  sgbm->setMode(mode);
  sgbm->compute(left_pad, right_pad, disparity);  // CV_16S, 16 x disparity, < 0 invalid

  for (int y = 0; y < h; ++y) {
    const auto* d = disparity.ptr<int16_t>(y) + n;
    float* s = shift[y];
    for (int x = 0; x < w; ++x)
      // Disparities at the window's ends are clamped guesses, not matches.
      s[x] = d[x] > 0 && d[x] < 16 * (n - 1) ? static_cast<float>(d[x] / 16.0 + offset)
                                              : std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace

void box_sums_into(const GrayImage& image, int window, cv::Mat_<int32_t>& sum, cv::Mat_<int32_t>& sum_sq) {
  require(window >= 1 && window % 2 == 1, "box window must be odd and >= 1", "box_sums", "use 7");
  const int w = image.cols, h = image.rows;
  const std::vector<int> cols = reflected_positions(w, window / 2), rows = reflected_positions(h, window / 2);
  sum.create(h, w);
  sum_sq.create(h, w);
  // Bands of rows; in each, the column sums over the window's rows slide down one row at a time
  // and each output row slides the window along them. Integers throughout, so exact.
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 32), [&](const tbb::blocked_range<int>& band) {
    std::vector<int32_t> col(static_cast<size_t>(w), 0), col_sq(static_cast<size_t>(w), 0);
    const auto add_row = [&](int padded_row, int32_t sign) {
      const uint8_t* p = image[rows[static_cast<size_t>(padded_row)]];
      for (int x = 0; x < w; ++x) {
        const int32_t v = p[x];
        col[static_cast<size_t>(x)] += sign * v, col_sq[static_cast<size_t>(x)] += sign * v * v;
      }
    };
    for (int j = 0; j < window; ++j) add_row(band.begin() + j, 1);
    for (int y = band.begin(); y < band.end(); ++y) {
      if (y > band.begin()) add_row(y - 1, -1), add_row(y - 1 + window, 1);
      int32_t a = 0, b = 0;
      for (int i = 0; i < window; ++i) {
        const auto c = static_cast<size_t>(cols[static_cast<size_t>(i)]);
        a += col[c], b += col_sq[c];
      }
      int32_t* s = sum[y];
      int32_t* q = sum_sq[y];
      for (int x = 0; x < w; ++x) {
        s[x] = a, q[x] = b;
        if (x + 1 == w) break;
        const auto in = static_cast<size_t>(cols[static_cast<size_t>(x + window)]);
        const auto out = static_cast<size_t>(cols[static_cast<size_t>(x)]);
        a += col[in] - col[out], b += col_sq[in] - col_sq[out];
      }
    }
  });
}

BoxSums box_sums(const GrayImage& image, int window) {
  BoxSums out;
  box_sums_into(image, window, out.sum, out.sum_sq);
  return out;
}

cv::Mat_<uint8_t> textureless_mask(const BoxSums& sums, int window, double min_texture_dn) {
  const TextureTest test(window, min_texture_dn);
  cv::Mat_<uint8_t> mask(sums.sum.size());
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      mask(y, x) = test.flat(sums.sum(y, x), sums.sum_sq(y, x)) ? uint8_t{255} : uint8_t{0};
  return mask;
}

void refine_shifts(const GrayImage& left, const GrayImage& right, const MatcherConfig& config,
                   FloatImage& shift) {
  if (config.refine_iterations == 0) return;
  refine_with_sums(left, right, config, box_sums(left, config.refine_window_px).sum, shift);
}

DepthImage match_depth(const GrayImage& left, const GrayImage& right, const StereoRig& rig,
                       const ShiftRange& range, const MatcherConfig& config, FloatImage* shift_out) {
  config.validate();
  require(!left.empty() && left.size() == right.size(), "left and right images must have the same size",
          "match_depth", "pass a rectified pair");
  require(range.max_shift >= range.min_shift, "empty shift range", "match_depth",
          "check the view's depth range");
  const int w = left.cols, h = left.rows;
  // Work and output images from the pool (image_pool.h): no page faults in the next view.
  FloatImage shift = pooled_image<float>(h, w);  // every pixel written by sgbm_shifts
  sgbm_shifts(left, right, range, config, shift);
  cv::Mat_<int32_t> sum = pooled_image<int32_t>(h, w), sum_sq = pooled_image<int32_t>(h, w);
  if (config.refine_iterations > 0 || config.min_texture_dn > 0.0)
    box_sums_into(left, config.refine_window_px, sum, sum_sq);
  // The texture test depends on the left image alone and discards a shift whether refined or not:
  // applied first, it spares the refinement of pixels that would be discarded anyway.
  if (config.min_texture_dn > 0.0) {
    const TextureTest test(config.refine_window_px, config.min_texture_dn);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (test.flat(sum(y, x), sum_sq(y, x))) shift(y, x) = std::numeric_limits<float>::quiet_NaN();
  }
  refine_with_sums(left, right, config, sum, shift);
  DepthImage depth = pooled_image(h, w, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!std::isfinite(shift(y, x))) continue;
      const double z = rig.depth_from_shift(shift(y, x));
      if (z > 0.0) depth(y, x) = static_cast<float>(z);
      else shift(y, x) = std::numeric_limits<float>::quiet_NaN();
    }
  if (shift_out) *shift_out = shift;
  return depth;
}

}  // namespace binfuse::sim
