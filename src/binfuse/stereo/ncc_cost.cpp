#include "binfuse/stereo/ncc_cost.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "binfuse/core/error.h"

namespace binfuse::stereo {
namespace {

size_t idx(int i) { return static_cast<size_t>(i); }

// Sum and sum of squares over every (2r+1)^2 window of a padded image; output (rows - 2r) x
// (cols - 2r), row-major, as doubles (exact: the values are integers far below 2^53).
void window_sums(const GrayImage& padded, int r, std::vector<double>& sum,
                 std::vector<double>& sum_sq) {
  const int rows = padded.rows - 2 * r, cols = padded.cols - 2 * r;
  sum.assign(idx(rows) * idx(cols), 0.0);
  sum_sq.assign(idx(rows) * idx(cols), 0.0);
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
      sum[idx(y) * idx(cols) + idx(x)] = static_cast<double>(s);
      sum_sq[idx(y) * idx(cols) + idx(x)] = static_cast<double>(q);
      s -= col_s[idx(x)];
      q -= col_q[idx(x)];
    }
  }
}

// n * sum_sq - sum^2 is n^2 times the window variance; exact in double for windows up to 101^2.
// Zero variance gets inverse norm 0, which makes NCC 0 and the cost 1 ("no information").
void inverse_norms(const std::vector<double>& sum, std::vector<double>& sum_sq_to_inv, double n) {
  for (size_t i = 0; i < sum.size(); ++i) {
    const double var = n * sum_sq_to_inv[i] - sum[i] * sum[i];
    sum_sq_to_inv[i] = var > 0.5 ? 1.0 / std::sqrt(var) : 0.0;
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
          "window_size_px", "use an odd window such as 7 (the default)");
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
  const double n = static_cast<double>(config.window_size_px) * config.window_size_px;
  window_sums(left_padded_, r, left_sum_, left_inv_norm_);
  inverse_norms(left_sum_, left_inv_norm_, n);
  // Right sums are indexed by padded column; window_sums drops r columns at each side, so shift
  // the index by r when reading (see block_costs).
  window_sums(right_padded_, r, right_sum_, right_inv_norm_);
  inverse_norms(right_sum_, right_inv_norm_, n);
}

void NccCost::block_costs(int y0, int y1, int shift, Workspace& ws, float* out) const {
  require(y0 >= 0 && y1 <= height_ && y0 <= y1, "row block out of the image", "NccCost",
          "call block_costs with 0 <= y0 <= y1 <= height");
  require(range_.contains(shift), "shift " + std::to_string(shift) + " outside the cost's range",
          "NccCost", "construct NccCost with a range that contains the shift");
  const int r = radius_, win = 2 * r + 1;
  const int wp = width_ + 2 * r;            // padded left width
  const int rp_cols = right_padded_.cols;   // padded right width
  const int right_sum_cols = rp_cols - 2 * r;
  const int offset = right_pad_left_ - r - shift;  // padded right column of padded left column 0
  const double n = static_cast<double>(win) * win;
  ws.column_sums.assign(idx(wp), 0);
  ws.prefix.resize(idx(wp) + 1);
  int32_t* col = ws.column_sums.data();
  int64_t* prefix = ws.prefix.data();

  auto add_row = [&](int padded_row, int sign) {
    const uint8_t* l = left_padded_[padded_row];
    const uint8_t* rr = right_padded_[padded_row] + offset;
    if (sign > 0)
      for (int c = 0; c < wp; ++c) col[c] += int32_t{l[c]} * int32_t{rr[c]};
    else
      for (int c = 0; c < wp; ++c) col[c] -= int32_t{l[c]} * int32_t{rr[c]};
  };
  for (int j = 0; j < win; ++j) add_row(y0 + j, +1);

  for (int y = y0; y < y1; ++y) {
    if (y > y0) {
      add_row(y + 2 * r, +1);  // window rows y-r..y+r are padded rows y..y+2r
      add_row(y - 1, -1);
    }
    prefix[0] = 0;
    for (int c = 0; c < wp; ++c) prefix[c + 1] = prefix[c] + col[c];
    const double* sl = left_sum_.data() + idx(y) * idx(width_);
    const double* il = left_inv_norm_.data() + idx(y) * idx(width_);
    // Right window centre of left pixel x: padded right column x - shift + right_pad_left_, whose
    // window sums sit at index (that column - r) of the right sum arrays.
    const size_t right_base = idx(y) * idx(right_sum_cols) + idx(right_pad_left_ - shift - r);
    const double* sr = right_sum_.data() + right_base;
    const double* ir = right_inv_norm_.data() + right_base;
    float* o = out + idx(y - y0) * idx(width_);
    for (int x = 0; x < width_; ++x) {
      const double cross = static_cast<double>(prefix[x + win] - prefix[x]);
      const double numerator = n * cross - sl[x] * sr[x];
      o[x] = cost_from_ncc(numerator * il[x] * ir[x]);
    }
  }
}

float NccCost::cost_at(int x, int y, int shift) const {
  require(x >= 0 && x < width_ && y >= 0 && y < height_, "pixel outside the image", "cost_at",
          "pass a pixel inside the left image");
  const int r = radius_;
  // Padded left (r border) and an unpadded view of the right image with clamped columns, so that
  // any shift works.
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
