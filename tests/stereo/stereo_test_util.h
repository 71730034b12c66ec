// Helpers for the stereo tests: random images, a brute-force NCC written from the textbook
// formula (two-pass means, explicit border clamping), independent of ncc_cost.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "binfuse/core/image.h"

namespace binfuse::test {

inline GrayImage random_image(int w, int h, unsigned seed, int lo = 0, int hi = 255) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(lo, hi);
  GrayImage img(h, w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(y, x) = static_cast<uint8_t>(d(rng));
  return img;
}

// 1 - NCC of pixel (x, y) at shift s (right pixel x - s), window (2r+1)^2, replicate borders;
// zero variance -> 1.
inline double brute_force_cost(const GrayImage& l, const GrayImage& r_img, int x, int y, int s,
                               int r) {
  auto at = [](const GrayImage& im, int yy, int xx) {
    return static_cast<double>(im(std::clamp(yy, 0, im.rows - 1), std::clamp(xx, 0, im.cols - 1)));
  };
  double ml = 0, mr = 0;
  const double n = (2.0 * r + 1) * (2.0 * r + 1);
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) {
      ml += at(l, y + j, x + i);
      mr += at(r_img, y + j, x + i - s);
    }
  ml /= n;
  mr /= n;
  double slr = 0, sll = 0, srr = 0;
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) {
      const double a = at(l, y + j, x + i) - ml, b = at(r_img, y + j, x + i - s) - mr;
      slr += a * b;
      sll += a * a;
      srr += b * b;
    }
  if (sll < 1e-9 || srr < 1e-9) return 1.0;
  return 1.0 - slr / std::sqrt(sll * srr);
}

}  // namespace binfuse::test
