#include "binfuse/stereo/confidence.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/core/target_clones.h"

namespace binfuse::stereo {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kNoShift = INT_MIN;
constexpr int kRowsPerBlock = 8;  // fixed, so the work split never depends on the thread count
// Columns per work unit in the exact mode: the per-pixel state of an 8 x 64 tile (14 KB) stays in
// L1 while the shifts stream past, where whole 1280-px rows (290 KB) did not: 12% faster on a
// full-resolution view (docs/confidence.md), bit-identical (exact integer sums).
constexpr int kExactTileWidth = 64;

size_t idx(long i) { return static_cast<size_t>(i); }

// exp(x) for the MLM terms, written so that the compiler vectorises the per-pixel loop (std::exp
// does not vectorise without -ffast-math). x is clamped to [-87, 88] (the float range: a term
// below e^-87 is 0 for the sum, one above e^88 already makes C_MLM ~ 0). Range reduction
// x = (i + f) ln 2 with i = round(x / ln 2), |f ln 2| <= 0.35, and a degree-5 Taylor polynomial:
// relative error < 1e-5, far below what matters for a confidence.
inline float fast_exp(float x) {
  x = x < -87.0f ? -87.0f : x;  // selects, not std::clamp, so that callers vectorise
  x = x > 88.0f ? 88.0f : x;
  const float t = x * 1.44269504f;
  // Round t to the nearest integer by adding 1.5 * 2^23 (exact for |t| < 2^22); the integer is
  // then in the low mantissa bits. (A float -> int conversion would block vectorisation.)
  const float shifted = t + 12582912.0f;
  const int32_t i = std::bit_cast<int32_t>(shifted) - 0x4B400000;
  const float u = (t - (shifted - 12582912.0f)) * 0.693147181f;
  const float p =
      1.0f + u * (1.0f + u * (0.5f + u * (1.0f / 6 + u * (1.0f / 24 + u * (1.0f / 120)))));
  return p * std::bit_cast<float>((i + 127) << 23);
}

// The per-pixel state update of one row at one shift (see compute_confidence), compiled for AVX2
// and baseline x86-64 and picked at load time; both give identical results (core/target_clones.h).
BINFUSE_TARGET_CLONES
// (__restrict: with seven arrays GCC would otherwise give up on runtime alias checks.)
void update_row(const float* __restrict costs, float* __restrict prev, float* __restrict sum,
                int32_t* __restrict descending, float* __restrict assigned_cost,
                const float* __restrict reference, const int32_t* __restrict s1, int shift,
                float k, int width) {
  const int previous_shift = shift - 1;
  for (int x = 0; x < width; ++x) {
    const float c = costs[x], p = prev[x];
    const bool minimum = (descending[x] != 0) & (p <= c) & (s1[x] != previous_shift);
    const float term = fast_exp((reference[x] - p) * k);
    sum[x] += minimum ? term : 0.0f;
    descending[x] = c < p ? 1 : 0;
    prev[x] = c;
    const float a = assigned_cost[x];
    assigned_cost[x] = s1[x] == shift ? c : a;
  }
}

}  // namespace

void validate(const ConfidenceConfig& config) {
  // The fix texts quote the defaults from the struct itself, so they cannot drift from it (F9).
  const ConfidenceConfig defaults;
  require(std::isfinite(config.mlm_sigma) && config.mlm_sigma >= 0.01 && config.mlm_sigma <= 100.0,
          "MLM sigma " + std::to_string(config.mlm_sigma) + " is outside 0.01..100", "mlm_sigma",
          fmt::format("use a sigma in cost units, e.g. {} (the default)", defaults.mlm_sigma));
  require(config.shift_margin_px >= 0 && config.shift_margin_px <= 1024,
          "shift margin must be in 0..1024 px", "shift_margin_px",
          fmt::format("use e.g. {} (the default)", defaults.shift_margin_px));
  require(config.tile_range_width_px >= 0, "tile range width must be >= 0 px (0 = the view's range)",
          "tile_range_width_px", fmt::format("use {} (exact, the default) or e.g. 64", defaults.tile_range_width_px));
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

  // Per pixel and shift, with a per-pixel reference cost R:
  //   s - 1 is a local minimum  <=>  descending[i] && prev[i] <= c   (prev = c(s - 1))
  //   sum[i] += exp(-(c(s-1) - R) k) for every local minimum other than s1
  // and at the end C_MLM = 1 / (1 + exp((c1 - R) k) sum), c1 = c(s1) captured on the way: the s1
  // term is 1 relative to itself whether or not s1 is a minimum (M u {s1} counts it once), and
  // nothing can divide by zero. The loop is branch-free so that it vectorises.
  // R = 1 (mid-range of c in [0, 2]) keeps every exponent within [-k, k], safe in float while
  // k <= 78 (sigma >= 0.08, the default 0.2 gives k = 12.5). For smaller sigma R = c1 itself,
  // computed up front by direct summation (terms can then only overflow towards C_MLM = 0, which
  // is the correct limit).
  const bool fixed_reference = k <= 78.0f;
  // Work units: blocks of kRowsPerBlock rows x tile_width columns, a fixed split, so the result
  // never depends on the thread count (and each unit's values not on the split: exact sums).
  const bool tiled = config.tile_range_width_px > 0 && !config.left_right_baseline;
  const int tile_width = tiled ? std::min(width, config.tile_range_width_px)
                               : config.left_right_baseline ? width : std::min(width, kExactTileWidth);
  const int tiles_x = (width + tile_width - 1) / tile_width;
  tbb::parallel_for(tbb::blocked_range<int>(0, blocks * tiles_x), [&](const tbb::blocked_range<int>& br) {
    NccCost::Workspace ws;
    const size_t n = idx(kRowsPerBlock) * idx(tile_width);
    std::vector<float> row_costs(idx(tile_width)), prev(n), c1(n), reference(n), sum(n);
    std::vector<int32_t> s1(n), descending(n);
    std::vector<float> right_best;
    std::vector<int> right_arg;
    for (int t = br.begin(); t != br.end(); ++t) {
      const int b = t / tiles_x, x0 = (t % tiles_x) * tile_width;
      const int y0 = b * kRowsPerBlock, y1 = std::min(height, y0 + kRowsPerBlock);
      const int tw = std::min(width, x0 + tile_width) - x0;  // this tile's width
      const size_t count = idx(y1 - y0) * idx(tw);
      int lowest = INT_MAX, highest = INT_MIN;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x0 + tw; ++x) {
          const size_t i = idx(y - y0) * idx(tw) + idx(x - x0);
          const float s = assigned_shifts(y, x);
          s1[i] = std::isfinite(s) && std::abs(s) < 1e6f ? static_cast<int>(std::lround(s)) : kNoShift;
          if (!range.contains(s1[i])) s1[i] = kNoShift;
          reference[i] = fixed_reference || s1[i] == kNoShift ? 1.0f : cost.cost_at(x, y, s1[i]);
          if (s1[i] != kNoShift) {
            lowest = std::min(lowest, s1[i]);
            highest = std::max(highest, s1[i]);
          }
        }
      if (lowest > highest) continue;  // no pixel with a shift: nothing to compute (all NaN)
      const ShiftRange curve = tiled ? ShiftRange{std::max(range.min_shift, lowest - config.shift_margin_px),
                                                  std::min(range.max_shift, highest + config.shift_margin_px)}
                                     : range;
      // prev = -inf and not descending: the first shift of the range can never be a minimum.
      std::fill_n(prev.begin(), count, -kInf);
      std::fill_n(sum.begin(), count, 0.0f);
      std::fill_n(c1.begin(), count, 0.0f);
      std::fill_n(descending.begin(), count, 0);
      if (config.left_right_baseline) {
        right_best.assign(count, kInf);
        right_arg.assign(count, kNoShift);
      }

      for (int s = curve.min_shift; s <= curve.max_shift; ++s) {
        cost.start_rows(y0, s, ws, x0, x0 + tw);
        for (int y = y0; y < y1; ++y) {
          // One row of costs, consumed while it is in L1.
          cost.next_row_costs(y, ws, row_costs.data());
          const size_t row = idx(y - y0) * idx(tw);
          update_row(row_costs.data(), prev.data() + row, sum.data() + row,
                     descending.data() + row, c1.data() + row, reference.data() + row,
                     s1.data() + row, s, k, tw);
          const float* cs = row_costs.data();
          if (config.left_right_baseline) {
            // (Whole rows here: x0 = 0, tw = width.) Right pixel x - s sees this cost;
            // winner-take-all over shifts (smallest shift wins).
            const int x_begin = std::max(0, s), x_end = std::min(width, width + s);
            for (int x = x_begin; x < x_end; ++x) {
              const size_t ir = row + idx(x - s);
              if (cs[x] < right_best[ir]) {
                right_best[ir] = cs[x];
                right_arg[ir] = s;
              }
            }
          }
        }
      }

      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x0 + tw; ++x) {
          const size_t i = idx(y - y0) * idx(tw) + idx(x - x0);
          if (s1[i] == kNoShift) continue;
          const double scale =
              fixed_reference ? std::exp((double(c1[i]) - double(reference[i])) * double(k)) : 1.0;
          const double mlm = 1.0 / (1.0 + scale * static_cast<double>(sum[i]));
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

PixelCostCurve pixel_cost_curve(const GrayImage& left, const GrayImage& right, const FloatImage& assigned_shifts,
                                const ShiftRange& range, int x, int y, const ConfidenceConfig& config) {
  PixelCostCurve out;
  out.curve = cost_curve(left, right, x, y, range, {config.window_size_px});
  out.assigned_shift = assigned_shifts(y, x);
  out.s1 = std::isfinite(out.assigned_shift) ? static_cast<int>(std::lround(out.assigned_shift)) : INT32_MIN;
  if (range.contains(out.s1)) {
    std::vector<float> costs;
    for (const auto& p : out.curve) costs.push_back(p.cost);
    out.confidence = confidence_of_curve(costs, range.min_shift, out.s1, config.mlm_sigma);
  }
  return out;
}

}  // namespace binfuse::stereo
