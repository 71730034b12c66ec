// Zero-mean normalised cross-correlation cost over integer stereo shifts (SPEC §3, paper §III-A).
// c(x, y, s) = 1 - NCC(x, y, s) on a square window, where the right pixel of left pixel x is
// x - s (s = x_l - x_r, SPEC §2.1: shifts may be negative). c is in [0, 2]; a window with zero
// variance in either image gets c = 1 ("no information").
//
// Borders: pixels outside an image take the value of the nearest border pixel (replicate), so
// every pixel and shift has a full window; a right window that lies wholly outside the right image
// is constant and therefore gets c = 1.
//
// Cost is computed with running window sums (O(1) per pixel and shift) and streamed over shifts:
// NccCost::block_costs gives the costs of a block of rows at one shift, so callers keep O(pixels)
// state instead of a cost volume. All window sums are exact integers, so results do not depend on
// how rows are split into blocks or threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "binfuse/core/image.h"

namespace binfuse::stereo {

// Inclusive range of integer shifts s = x_l - x_r.
struct ShiftRange {
  int min_shift = 0;
  int max_shift = -1;
  int count() const { return max_shift - min_shift + 1; }
  bool empty() const { return max_shift < min_shift; }
  bool contains(int s) const { return s >= min_shift && s <= max_shift; }
};

struct NccConfig {
  int window_size_px = 7;  // side of the square window, odd, 3..101 (SPEC §3 default 7x7)
};

// Throws binfuse::Error unless the inputs are usable: same size, non-empty, window odd, within
// 3..101 and not larger than the image, range non-empty and not wider than 4096 shifts.
void validate_ncc_inputs(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
                         const NccConfig& config);

class NccCost {
 public:
  // Precomputes padded images and the per-pixel window sums of both images (O(pixels)).
  NccCost(const GrayImage& left, const GrayImage& right, const ShiftRange& range,
          const NccConfig& config);

  int width() const { return width_; }
  int height() const { return height_; }
  const ShiftRange& range() const { return range_; }
  int window_size_px() const { return 2 * radius_ + 1; }

  // Scratch memory of one thread for block_costs (reused across calls).
  struct Workspace {
    std::vector<int32_t> column_sums;
    std::vector<uint32_t> prefix;
    int first_row = -1, next_row = -1, shift = 0;  // state of a row stream (start_rows / next_row_costs)
    int x_begin = 0, x_end = 0;                    // its columns
  };
  // Row stream at one shift: start_rows(y0, s) then next_row_costs for rows y0, y0 + 1, ... in
  // order (each O(width)); lets callers consume a row while it is in cache. The stream covers
  // columns [x_begin, x_end) (x_end < 0: the whole width) and next_row_costs writes x_end - x_begin
  // costs, those of column x_begin first; the costs do not depend on the column range (all sums
  // are exact integers), so tiles give the same values as whole rows.
  void start_rows(int y0, int shift, Workspace& workspace, int x_begin = 0, int x_end = -1) const;
  void next_row_costs(int y, Workspace& workspace, float* row_out) const;
  // Costs of rows [y0, y1) at shift `shift` (must lie in range()) into out[(y - y0) * width + x].
  // Const and thread-safe: different threads use different workspaces.
  void block_costs(int y0, int y1, int shift, Workspace& workspace, float* out) const;

  // Cost of one pixel and shift by direct summation over the window (O(window); for dumps and
  // spot checks). Any integer shift is allowed, also outside range().
  float cost_at(int x, int y, int shift) const;

 private:
  int width_ = 0, height_ = 0, radius_ = 0;
  ShiftRange range_;
  int right_pad_left_ = 0;  // columns added left of the right image
  GrayImage left_padded_, right_padded_;
  // Window sums of the left image per pixel, and of the right image per padded column (exact
  // integers), and 1 / sqrt(n^2 var) (0 for zero variance).
  std::vector<int32_t> left_sum_, right_sum_;
  std::vector<float> left_inv_norm_, right_inv_norm_;
  // Windows up to 13x13 keep the NCC numerator n * sum(l r) - sum(l) sum(r) exactly in int32
  // (|value| < 169^2 * 255^2 < 2^31), which vectorises; larger windows use exact doubles.
  bool int32_numerator_ = true;
};

// Full cost volume, one image per shift (range.min_shift first). O(pixels x shifts) memory: for
// tests and small images only.
std::vector<FloatImage> ncc_cost_volume(const GrayImage& left, const GrayImage& right,
                                        const ShiftRange& range, const NccConfig& config);

struct CostCurvePoint {
  int shift = 0;
  float cost = 0.0f;
};
// The cost curve of pixel (x, y) over the range (for inspection: `binfuse confidence --cost-curve`).
std::vector<CostCurvePoint> cost_curve(const GrayImage& left, const GrayImage& right, int x, int y,
                                       const ShiftRange& range, const NccConfig& config);

}  // namespace binfuse::stereo
