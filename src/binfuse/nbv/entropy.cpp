#include "binfuse/nbv/entropy.h"

#include <algorithm>
#include <cmath>

namespace binfuse::nbv {

double digamma(double x) {
  double shift = 0.0;
  while (x < 10.0) {
    shift -= 1.0 / x;
    x += 1.0;
  }
  const double inv = 1.0 / x, inv2 = inv * inv;
  // psi(x) ~ ln x - 1/(2x) - sum B_2k / (2k x^2k)
  const double series =
      inv2 * (1.0 / 12.0 - inv2 * (1.0 / 120.0 - inv2 * (1.0 / 252.0 - inv2 * (1.0 / 240.0 - inv2 / 132.0))));
  return shift + std::log(x) - 0.5 * inv - series;
}

double beta_entropy(double a, double b) {
  const double log_beta = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
  return log_beta - (a - 1.0) * digamma(a) - (b - 1.0) * digamma(b) + (a + b - 2.0) * digamma(a + b);
}

double beta_information_gain(double a, double b, double pi) {
  const double after = pi * beta_entropy(a + 1.0, b) + (1.0 - pi) * beta_entropy(a, b + 1.0);
  return (beta_entropy(a, b) - after) / std::log(2.0);
}

double gaussian_information_gain(double sigma2, double tau2) { return 0.5 * std::log2(1.0 + sigma2 / tau2); }

namespace {
constexpr double kLog2SizeMin = -4.0;
constexpr double kNodesPerOctave = 8.0;
}  // namespace

BetaGainTable::BetaGainTable() : table_(static_cast<size_t>(kSizeNodes) * kMeanNodes) {
  for (int i = 0; i < kSizeNodes; ++i) {
    const double s = std::exp2(kLog2SizeMin + i / kNodesPerOctave);
    for (int j = 0; j < kMeanNodes; ++j) {
      // Means at the ends are clamped inside (0, 1): a Beta has a, b > 0.
      const double m = std::clamp(j / double(kMeanNodes - 1), 1e-4, 1.0 - 1e-4);
      table_[static_cast<size_t>(i) * kMeanNodes + static_cast<size_t>(j)] =
          static_cast<float>(beta_information_gain(m * s, (1.0 - m) * s, m));
    }
  }
}

double BetaGainTable::operator()(float a, float b) const {
  const double s = static_cast<double>(a) + static_cast<double>(b);
  if (!(s > 0.0)) return 0.0;
  const double u = std::clamp((std::log2(s) - kLog2SizeMin) * kNodesPerOctave, 0.0, double(kSizeNodes - 1));
  const double v = std::clamp(static_cast<double>(a) / s * (kMeanNodes - 1), 0.0, double(kMeanNodes - 1));
  const int i = std::min(static_cast<int>(u), kSizeNodes - 2), j = std::min(static_cast<int>(v), kMeanNodes - 2);
  const double fu = u - i, fv = v - j;
  const float* row0 = &table_[static_cast<size_t>(i) * kMeanNodes + static_cast<size_t>(j)];
  const float* row1 = row0 + kMeanNodes;
  return (1.0 - fu) * ((1.0 - fv) * row0[0] + fv * row0[1]) + fu * ((1.0 - fv) * row1[0] + fv * row1[1]);
}

}  // namespace binfuse::nbv
