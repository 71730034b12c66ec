#include "binfuse/stereo/ncc_cost.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "binfuse/core/error.h"
#include "binfuse/core/target_clones.h"

namespace binfuse::stereo {
namespace {

size_t idx(int i) { return static_cast<size_t>(i); }

// Sum and sum of squares over every (2r+1)^2 window of a padded image; output (rows - 2r) x
// (cols - 2r), row-major. Sums are exact integers; the squares go straight into the inverse norm
// 1 / sqrt(n sum_sq - sum^2), 0 for zero variance (which makes NCC 0 and the cost 1).
void window_sums(const GrayImage& padded, int r, std::vector<int32_t>& sum,
                 std::vector<float>& inv_norm) {
  const int rows = padded.rows - 2 * r, cols = padded.cols - 2 * r;
  const int64_t n = int64_t{2 * r + 1} * (2 * r + 1);
  sum.assign(idx(rows) * idx(cols), 0);
  inv_norm.assign(idx(rows) * idx(cols), 0.0f);
  std::vector<int64_t> col_s(idx(padded.cols)), col_q(idx(padded.cols));
  for (int y = 0; y < rows; ++y) {
    std::fill(col_s.begin(), col_s.end(), 0);
    std::fill(col_q.begin(), col_q.end(), 0);
    for (int j = 0; j <= 2 * r; ++j) {
      const uint8_t* p = padded[y + j];
      for (int c = 0; c < padded.cols; ++c) {
        col_s[idx(c)] += p[c];
        col_q[idx(c)] += int64_t{p[c]} * p[c];
      }
    }
    int64_t s = 0, q = 0;
    for (int c = 0; c < 2 * r; ++c) {
      s += col_s[idx(c)];
      q += col_q[idx(c)];
    }
    for (int x = 0; x < cols; ++x) {
      s += col_s[idx(x + 2 * r)];
      q += col_q[idx(x + 2 * r)];
      const size_t i = idx(y) * idx(cols) + idx(x);
      sum[i] = static_cast<int32_t>(s);
      const int64_t var = n * q - s * s;  // n^2 times the variance, exact
      inv_norm[i] = var > 0 ? static_cast<float>(1.0 / std::sqrt(static_cast<double>(var))) : 0.0f;
      s -= col_s[idx(x)];
      q -= col_q[idx(x)];
    }
  }
}

float cost_from_ncc(double ncc) {
  // Rounding can push |NCC| a hair above 1; the cost must stay in [0, 2].
  return static_cast<float>(1.0 - std::clamp(ncc, -1.0, 1.0));
}

}  // namespace

void validate_ncc_inputs(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                         const NccConfig& config) {
  require(!left.empty() && !right.empty(), "left or right image is empty", "stereo pair",
          "pass both images of the rectified pattern pair");
  require(left.size() == right.size(),
          "left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
              " but right image is " + std::to_string(right.cols) + "x" +
              std::to_string(right.rows),
          "stereo pair", "pass the two images of one rectified pair (same size)");
  const int w = config.window_size_px;
  require(w % 2 == 1 && w >= 3 && w <= 101,
          "window size " + std::to_string(w) + " px is not an odd number in 3..101",
          "window_size_px", "use an odd window such as " + std::to_string(NccConfig{}.window_size_px) + " (the default)");
  require(w <= left.cols && w <= left.rows,
          "window size " + std::to_string(w) + " px is larger than the image (" +
              std::to_string(left.cols) + "x" + std::to_string(left.rows) + ")",
          "window_size_px", "use a smaller window");
  require(!range.empty(),
          "shift range [" + std::to_string(range.min_shift) + ", " +
              std::to_string(range.max_shift) + "] is empty",
          "shift range", "give min_shift <= max_shift (or a depth map with valid pixels)");
  require(range.count() <= 4096, "shift range is wider than 4096 shifts", "shift range",
          "check the depth/disparity map and the camera's baseline and principal points");
}

NccCost::NccCost(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                 const NccConfig& config) {
  validate_ncc_inputs(left, right, range, config);
  width_ = left.cols;
  height_ = left.rows;
  radius_ = config.window_size_px / 2;
  range_ = range;
  const int r = radius_;
  // Right image padding so that every window of every shift in the range is inside the buffer.
  right_pad_left_ = std::max(0, range.max_shift) + r;
  const int right_pad_right = std::max(0, -range.min_shift) + r;
  cv::copyMakeBorder(left, left_padded_, r, r, r, r, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(right, right_padded_, r, r, right_pad_left_, right_pad_right,
                     cv::BORDER_REPLICATE);
  window_sums(left_padded_, r, left_sum_, left_inv_norm_);
  // Right sums are indexed by padded column; window_sums drops r columns at each side, so shift
  // the index by r when reading (see block_costs).
  window_sums(right_padded_, r, right_sum_, right_inv_norm_);
  int32_numerator_ = config.window_size_px <= 13;
}

void NccCost::block_costs(int y0, int y1, int shift, Workspace& ws, float* out) const {
  require(y0 >= 0 && y1 <= height_ && y0 <= y1, "row block out of the image", "NccCost",
          "call block_costs with 0 <= y0 <= y1 <= height");
  if (y0 == y1) return;
  start_rows(y0, shift, ws);
  for (int y = y0; y < y1; ++y) next_row_costs(y, ws, out + idx(y - y0) * idx(width_));
}

namespace {
// The cost of one pixel and shift from its window sums; shared by the row kernel and cost_at so
// that both give bit-identical values. Rounding can push |NCC| a hair above 1; the cost must stay
// in [0, 2]. (Selects, not std::clamp, so that the row loop vectorises.)
inline float cost_int32(int32_t n, int32_t cross, int32_t sl, int32_t sr, float il, float ir) {
  const int32_t numerator = n * cross - sl * sr;
  float ncc = static_cast<float>(numerator) * il * ir;
  ncc = ncc > 1.0f ? 1.0f : ncc;
  ncc = ncc < -1.0f ? -1.0f : ncc;
  return 1.0f - ncc;
}
inline float cost_double(double n, double cross, int32_t sl, int32_t sr, float il, float ir) {
  const double numerator = n * cross - static_cast<double>(sl) * static_cast<double>(sr);
  return cost_from_ncc(numerator * static_cast<double>(il) * static_cast<double>(ir));
}

// l * r of two 8-bit values fits 16 bits unsigned; written so that the vectoriser uses 16-bit
// multiplies (SSE2 has no 32-bit one).
inline int32_t product(uint8_t a, uint8_t b) {
  return static_cast<uint16_t>(static_cast<uint16_t>(a) * static_cast<uint16_t>(b));
}

// The hot loops, compiled twice (AVX2 and baseline x86-64) and picked at load time by the CPU;
// both give identical results (core/target_clones.h).
#define BINFUSE_HOT_LOOP BINFUSE_TARGET_CLONES

BINFUSE_HOT_LOOP void add_products(int32_t* col, const uint8_t* l, const uint8_t* r, int n) {
  for (int c = 0; c < n; ++c) col[c] += product(l[c], r[c]);
}

BINFUSE_HOT_LOOP void slide_products(int32_t* col, const uint8_t* l_in, const uint8_t* r_in,
                                     const uint8_t* l_out, const uint8_t* r_out, int n) {
  for (int c = 0; c < n; ++c) col[c] += product(l_in[c], r_in[c]) - product(l_out[c], r_out[c]);
}

BINFUSE_HOT_LOOP void costs_int32(float* o, const uint32_t* prefix, int win, const int32_t* sl,
                                  const int32_t* sr, const float* il, const float* ir, int width) {
  const int32_t n32 = win * win;
  for (int x = 0; x < width; ++x)
    o[x] = cost_int32(n32, static_cast<int32_t>(prefix[x + win] - prefix[x]), sl[x], sr[x], il[x], ir[x]);
}
// The default 7x7 window: the horizontal window sum as seven adds, which vectorise, instead of
// the sequential prefix sum (same exact integer, so the same result).
BINFUSE_HOT_LOOP void costs_int32_window7(float* o, const int32_t* col, const int32_t* sl,
                                          const int32_t* sr, const float* il, const float* ir,
                                          int width) {
  for (int x = 0; x < width; ++x) {
    const int32_t cross =
        col[x] + col[x + 1] + col[x + 2] + col[x + 3] + col[x + 4] + col[x + 5] + col[x + 6];
    o[x] = cost_int32(49, cross, sl[x], sr[x], il[x], ir[x]);
  }
}
}  // namespace

void NccCost::start_rows(int y0, int shift, Workspace& ws, int x_begin, int x_end) const {
  // Checked with if/throw, not require(): this runs once per block and shift, and require() would
  // build its message strings every time.
  if (y0 < 0 || y0 >= height_)
    throw Error("row outside the image", "NccCost", "start the row stream at a row of the image");
  if (!range_.contains(shift))
    throw Error("shift " + std::to_string(shift) + " outside the cost's range", "NccCost",
                "construct NccCost with a range that contains the shift");
  if (x_end < 0) x_end = width_;
  if (x_begin < 0 || x_begin >= x_end || x_end > width_)
    throw Error("column range outside the image", "NccCost", "pass 0 <= x_begin < x_end <= width");
  const int r = radius_, win = 2 * r + 1, wp = x_end - x_begin + 2 * r;
  // Padded right column of padded left column x_begin.
  const int offset = right_pad_left_ - r - shift + x_begin;
  ws.column_sums.assign(idx(wp), 0);
  ws.prefix.resize(idx(wp) + 1);
  int32_t* col = ws.column_sums.data();
  // Window rows y0-r..y0+r are padded rows y0..y0+2r.
  for (int j = 0; j < win; ++j) {
    const uint8_t* l = left_padded_[y0 + j] + x_begin;
    const uint8_t* rr = right_padded_[y0 + j] + offset;
    add_products(col, l, rr, wp);
  }
  ws.first_row = ws.next_row = y0;
  ws.shift = shift;
  ws.x_begin = x_begin;
  ws.x_end = x_end;
}

void NccCost::next_row_costs(int y, Workspace& ws, float* o) const {
  if (y != ws.next_row || y >= height_)  // (not require(): once per row and shift)
    throw Error("rows of a stream must come in order", "NccCost",
                "call start_rows first, then next_row_costs for y0, y0 + 1, ...");
  const int r = radius_, win = 2 * r + 1;
  const int x0 = ws.x_begin, n = ws.x_end - ws.x_begin, wp = n + 2 * r;
  const int shift = ws.shift;
  const int offset = right_pad_left_ - r - shift + x0;  // padded right column of padded left column x0
  const int right_sum_cols = right_padded_.cols - 2 * r;
  int32_t* col = ws.column_sums.data();
  uint32_t* prefix = ws.prefix.data();
  if (y > ws.first_row) {
    // Slide the window down: add padded row y + 2r, remove padded row y - 1.
    const uint8_t* ln = left_padded_[y + 2 * r] + x0;
    const uint8_t* rn = right_padded_[y + 2 * r] + offset;
    const uint8_t* lo = left_padded_[y - 1] + x0;
    const uint8_t* ro = right_padded_[y - 1] + offset;
    slide_products(col, ln, rn, lo, ro, wp);
  }
  ws.next_row = y + 1;
  const int32_t* sl = left_sum_.data() + idx(y) * idx(width_) + idx(x0);
  const float* il = left_inv_norm_.data() + idx(y) * idx(width_) + idx(x0);
  // Right window centre of left pixel x: padded right column x - shift + right_pad_left_, whose
  // window sums sit at index (that column - r) of the right sum arrays.
  const size_t right_base = idx(y) * idx(right_sum_cols) + idx(right_pad_left_ - shift - r + x0);
  const int32_t* sr = right_sum_.data() + right_base;
  const float* ir = right_inv_norm_.data() + right_base;
  if (win == 7) {
    costs_int32_window7(o, col, sl, sr, il, ir, n);
    return;
  }
  // Prefix sums in uint32 with wrap-around: differences of two prefixes are exact as long as
  // the true window sum is below 2^32 (at most 101^2 * 255^2 < 2^30).
  prefix[0] = 0;
  for (int c = 0; c < wp; ++c) prefix[c + 1] = prefix[c] + static_cast<uint32_t>(col[c]);
  if (int32_numerator_) {
    costs_int32(o, prefix, win, sl, sr, il, ir, n);
  } else {
    const double nn = static_cast<double>(win) * win;
    for (int x = 0; x < n; ++x)
      o[x] = cost_double(nn, static_cast<double>(prefix[x + win] - prefix[x]), sl[x], sr[x], il[x], ir[x]);
  }
}

float NccCost::cost_at(int x, int y, int shift) const {
  if (x < 0 || x >= width_ || y < 0 || y >= height_)  // (not require(): called per pixel)
    throw Error("pixel outside the image", "cost_at", "pass a pixel inside the left image");
  const int r = radius_, win = 2 * r + 1;
  if (range_.contains(shift)) {
    // Inside the range the padded buffers hold every window: the same sums as the row kernel.
    const int offset = right_pad_left_ - r - shift;
    int64_t cross = 0;
    for (int j = 0; j < win; ++j) {
      const uint8_t* l = left_padded_[y + j] + x;
      const uint8_t* rr = right_padded_[y + j] + x + offset;
      for (int i = 0; i < win; ++i) cross += product(l[i], rr[i]);
    }
    const size_t li = idx(y) * idx(width_) + idx(x);
    const size_t ri = idx(y) * idx(right_padded_.cols - 2 * r) + idx(x + right_pad_left_ - shift - r);
    return int32_numerator_
               ? cost_int32(win * win, static_cast<int32_t>(cross), left_sum_[li], right_sum_[ri],
                            left_inv_norm_[li], right_inv_norm_[ri])
               : cost_double(static_cast<double>(win) * win, static_cast<double>(cross),
                             left_sum_[li], right_sum_[ri], left_inv_norm_[li], right_inv_norm_[ri]);
  }
  // Outside the range: an unpadded view of the right image with clamped columns.
  const cv::Mat right = right_padded_(cv::Rect(right_pad_left_, r, width_, height_));
  int64_t sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
  for (int j = -r; j <= r; ++j) {
    const int yr = std::clamp(y + j, 0, height_ - 1);
    for (int i = -r; i <= r; ++i) {
      const int64_t l = left_padded_(y + j + r, x + i + r);
      const int64_t v = right.at<uint8_t>(yr, std::clamp(x + i - shift, 0, width_ - 1));
      sl += l;
      sr += v;
      sll += l * l;
      srr += v * v;
      slr += l * v;
    }
  }
  const int64_t n = int64_t{2 * r + 1} * (2 * r + 1);
  const double var_l = static_cast<double>(n * sll - sl * sl);
  const double var_r = static_cast<double>(n * srr - sr * sr);
  if (var_l <= 0.5 || var_r <= 0.5) return 1.0f;
  return cost_from_ncc(static_cast<double>(n * slr - sl * sr) / std::sqrt(var_l * var_r));
}

std::vector<FloatImage> ncc_cost_volume(const GrayImage& left, const GrayImage& right,
                                        const ShiftRange& range, const NccConfig& config) {
  const NccCost cost(left, right, range, config);
  std::vector<FloatImage> volume;
  NccCost::Workspace ws;
  for (int s = range.min_shift; s <= range.max_shift; ++s) {
    FloatImage costs(left.rows, left.cols);
    cost.block_costs(0, left.rows, s, ws, costs[0]);
    volume.push_back(costs);
  }
  return volume;
}

std::vector<CostCurvePoint> cost_curve(const GrayImage& left, const GrayImage& right, int x, int y,
                                       const ShiftRange& range, const NccConfig& config) {
  const NccCost cost(left, right, range, config);
  require(x >= 0 && x < left.cols && y >= 0 && y < left.rows,
          "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
              std::to_string(left.cols) + "x" + std::to_string(left.rows) + " image",
          "cost curve pixel", "give x in [0, width) and y in [0, height)");
  std::vector<CostCurvePoint> curve;
  for (int s = range.min_shift; s <= range.max_shift; ++s) curve.push_back({s, cost.cost_at(x, y, s)});
  return curve;
}

}  // namespace binfuse::stereo
