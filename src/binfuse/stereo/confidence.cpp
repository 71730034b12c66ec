#include "binfuse/stereo/confidence.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"

namespace binfuse::stereo {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kNoShift = INT_MIN;
constexpr int kRowsPerBlock = 16;  // fixed, so the work split never depends on the thread count

size_t idx(long i) { return static_cast<size_t>(i); }

enum : uint8_t { kDescending = 1, kAssignedIsMinimum = 2, kHaveAssignedCost = 4 };

// Running MLM denominator sum_m exp(-c_m k) kept as (min cost m, sum of exp(-(c - m) k)) so that
// no term underflows whatever sigma is (log-sum-exp streaming).
inline void add_minimum(float c, float k, float& min_cost, float& sum) {
  if (c < min_cost) {
    sum = sum * std::exp((c - min_cost) * k) + 1.0f;  // exp(-inf) = 0 on the first minimum
    min_cost = c;
  } else {
    sum += std::exp((min_cost - c) * k);
  }
}

// C_MLM from the running denominator and the assigned cost c1 (k = 1 / (2 sigma^2)).
inline double mlm_value(double c1, bool assigned_is_minimum, double min_cost, double sum, double k) {
  const double ref = std::min(min_cost, c1);
  double total = std::isfinite(min_cost) ? sum * std::exp((ref - min_cost) * k) : 0.0;
  const double assigned = std::exp((ref - c1) * k);
  if (!assigned_is_minimum) total += assigned;
  return assigned / total;  // total >= assigned > 0: s1 is always in the denominator
}

}  // namespace

void validate(const ConfidenceConfig& config) {
  require(std::isfinite(config.mlm_sigma) && config.mlm_sigma >= 0.01 && config.mlm_sigma <= 100.0,
          "MLM sigma " + std::to_string(config.mlm_sigma) + " is outside 0.01..100", "mlm_sigma",
          "use a sigma in cost units, e.g. 0.3 (the default)");
  require(config.shift_margin_px >= 0 && config.shift_margin_px <= 1024,
          "shift margin must be in 0..1024 px", "shift_margin_px", "use e.g. 16 (the default)");
}

FloatImage shifts_from_depth(const DepthImage& depth_mm, const StereoRig& rig) {
  require(!depth_mm.empty(), "depth image is empty", "depth", "pass the view's raw depth map");
  rig.validate("stereo rig");
  require(depth_mm.cols == rig.left.width && depth_mm.rows == rig.left.height,
          "depth image is " + std::to_string(depth_mm.cols) + "x" + std::to_string(depth_mm.rows) +
              " but the camera is " + std::to_string(rig.left.width) + "x" +
              std::to_string(rig.left.height),
          "depth", "pass the depth map that belongs to the camera file (same size)");
  FloatImage shifts(depth_mm.size(), kNaN);
  for (int y = 0; y < depth_mm.rows; ++y)
    for (int x = 0; x < depth_mm.cols; ++x)
      if (is_valid_depth(depth_mm(y, x)))
        shifts(y, x) = static_cast<float>(rig.shift_from_depth(depth_mm(y, x)));
  return shifts;
}

FloatImage shifts_from_disparity(const cv::Mat& disparity, double scale, int sign) {
  require(!disparity.empty() && disparity.channels() == 1,
          "disparity map is empty or has more than one channel", "disparity",
          "pass a single-channel disparity image (8/16-bit PNG or float TIFF)");
  require(std::isfinite(scale) && scale > 0.0, "disparity scale must be positive",
          "disparity_scale", "use e.g. 0.25 for Middlebury's disp2.png");
  require(sign == 1 || sign == -1, "shift sign must be +1 or -1", "shift_sign",
          "+1 when x_r = x_l - d (Middlebury), -1 when x_r = x_l + d");
  cv::Mat values;
  disparity.convertTo(values, CV_32F);
  FloatImage shifts(disparity.size(), kNaN);
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x) {
      const float v = values.at<float>(y, x);
      if (std::isfinite(v) && v != 0.0f) shifts(y, x) = static_cast<float>(sign * scale * v);
    }
  return shifts;
}

ShiftRange shift_range_of(const FloatImage& shifts, int margin_px) {
  int lo = INT_MAX, hi = INT_MIN;
  for (int y = 0; y < shifts.rows; ++y)
    for (int x = 0; x < shifts.cols; ++x) {
      const float s = shifts(y, x);
      if (!std::isfinite(s) || std::abs(s) > 1e6f) continue;
      const int si = static_cast<int>(std::lround(s));
      lo = std::min(lo, si);
      hi = std::max(hi, si);
    }
  if (lo > hi) return {};  // empty
  return {lo - margin_px, hi + margin_px};
}

ConfidenceMaps compute_confidence(const GrayImage& left, const GrayImage& right,
                                  const FloatImage& assigned_shifts, const ShiftRange& range,
                                  const ConfidenceConfig& config) {
  validate(config);
  const NccCost cost(left, right, range, NccConfig{config.window_size_px});
  require(assigned_shifts.size() == left.size(),
          "disparity/depth map is " + std::to_string(assigned_shifts.cols) + "x" +
              std::to_string(assigned_shifts.rows) + " but the images are " +
              std::to_string(left.cols) + "x" + std::to_string(left.rows),
          "assigned shifts", "pass the depth or disparity map of this pair (same size)");
  const int width = left.cols, height = left.rows;
  ConfidenceMaps maps;
  maps.range = range;
  maps.confidence = FloatImage(left.size(), kNaN);
  maps.mlm = FloatImage(left.size(), kNaN);
  maps.ncc = FloatImage(left.size(), kNaN);
  if (config.left_right_baseline) maps.left_right = FloatImage(left.size(), kNaN);
  const float k = static_cast<float>(1.0 / (2.0 * config.mlm_sigma * config.mlm_sigma));
  const int blocks = (height + kRowsPerBlock - 1) / kRowsPerBlock;

  tbb::parallel_for(tbb::blocked_range<int>(0, blocks), [&](const tbb::blocked_range<int>& br) {
    NccCost::Workspace ws;
    const size_t n = idx(kRowsPerBlock) * idx(width);
    std::vector<float> costs(n), prev(n), c1(n), min_cost(n), sum(n);
    std::vector<int> s1(n);
    std::vector<uint8_t> flags(n);
    std::vector<float> right_best;
    std::vector<int> right_arg;
    for (int b = br.begin(); b != br.end(); ++b) {
      const int y0 = b * kRowsPerBlock, y1 = std::min(height, y0 + kRowsPerBlock);
      const size_t count = idx(y1 - y0) * idx(width);
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) {
          const size_t i = idx(y - y0) * idx(width) + idx(x);
          const float s = assigned_shifts(y, x);
          s1[i] = std::isfinite(s) && std::abs(s) < 1e6f ? static_cast<int>(std::lround(s)) : kNoShift;
        }
      // prev = -inf and no "descending" flag: the first shift of the range can never be a minimum.
      std::fill_n(prev.begin(), count, -kInf);
      std::fill_n(min_cost.begin(), count, kInf);
      std::fill_n(sum.begin(), count, 0.0f);
      std::fill_n(c1.begin(), count, kNaN);
      std::fill_n(flags.begin(), count, uint8_t{0});
      if (config.left_right_baseline) {
        right_best.assign(count, kInf);
        right_arg.assign(count, kNoShift);
      }

      for (int s = range.min_shift; s <= range.max_shift; ++s) {
        cost.block_costs(y0, y1, s, ws, costs.data());
        for (size_t i = 0; i < count; ++i) {
          const float c = costs[i];
          uint8_t f = flags[i];
          if ((f & kDescending) && prev[i] <= c) {  // s - 1 is a local minimum
            add_minimum(prev[i], k, min_cost[i], sum[i]);
            if (s - 1 == s1[i]) f |= kAssignedIsMinimum;
          }
          f = static_cast<uint8_t>(c < prev[i] ? (f | kDescending) : (f & ~kDescending));
          if (s == s1[i]) {
            c1[i] = c;
            f |= kHaveAssignedCost;
          }
          flags[i] = f;
          prev[i] = c;
        }
        if (config.left_right_baseline) {
          // Right pixel x - s sees this cost; winner-take-all over shifts (smallest shift wins ties).
          for (int y = y0; y < y1; ++y) {
            const size_t row = idx(y - y0) * idx(width);
            const int x_begin = std::max(0, s), x_end = std::min(width, width + s);
            for (int x = x_begin; x < x_end; ++x) {
              const size_t ir = row + idx(x - s);
              if (costs[row + idx(x)] < right_best[ir]) {
                right_best[ir] = costs[row + idx(x)];
                right_arg[ir] = s;
              }
            }
          }
        }
      }

      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) {
          const size_t i = idx(y - y0) * idx(width) + idx(x);
          if (s1[i] == kNoShift || !(flags[i] & kHaveAssignedCost)) continue;
          const double mlm = mlm_value(c1[i], flags[i] & kAssignedIsMinimum, min_cost[i], sum[i], k);
          const double ncc_factor = (2.0 - c1[i]) / 2.0;  // (NCC + 1) / 2 with NCC = 1 - c
          maps.mlm(y, x) = static_cast<float>(mlm);
          maps.ncc(y, x) = 1.0f - c1[i];
          maps.confidence(y, x) = static_cast<float>(std::clamp(ncc_factor * mlm, 0.0, 1.0));
          if (config.left_right_baseline) {
            const int xr = x - s1[i];
            if (xr >= 0 && xr < width && right_arg[idx(y - y0) * idx(width) + idx(xr)] != kNoShift)
              maps.left_right(y, x) = -static_cast<float>(
                  std::abs(s1[i] - right_arg[idx(y - y0) * idx(width) + idx(xr)]));
          }
        }
    }
  });

  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float s = assigned_shifts(y, x);
      if (!std::isfinite(s)) continue;
      ++maps.pixels_with_shift;
      if (!range.contains(static_cast<int>(std::lround(s)))) ++maps.pixels_outside_range;
    }
  return maps;
}

CurveConfidence confidence_of_curve(const std::vector<float>& costs, int min_shift,
                                    int assigned_shift, double mlm_sigma) {
  const int n = static_cast<int>(costs.size());
  require(assigned_shift >= min_shift && assigned_shift < min_shift + n,
          "assigned shift outside the cost curve", "confidence_of_curve",
          "pass a curve whose range contains the assigned shift");
  CurveConfidence out;
  for (int i = 1; i + 1 < n; ++i)
    if (costs[idx(i)] < costs[idx(i - 1)] && costs[idx(i)] <= costs[idx(i + 1)])
      out.local_minima.push_back(min_shift + i);
  const double k = 1.0 / (2.0 * mlm_sigma * mlm_sigma);
  const double c1 = costs[idx(assigned_shift - min_shift)];
  double denominator = 0.0;
  bool assigned_counted = false;
  for (int m : out.local_minima) {
    // Relative to c1 so that nothing underflows for the usual sigmas.
    denominator += std::exp(-(costs[idx(m - min_shift)] - c1) * k);
    assigned_counted = assigned_counted || m == assigned_shift;
  }
  if (!assigned_counted) denominator += 1.0;
  out.mlm = 1.0 / denominator;
  out.confidence = std::clamp((2.0 - c1) / 2.0 * out.mlm, 0.0, 1.0);
  return out;
}

}  // namespace binfuse::stereo
