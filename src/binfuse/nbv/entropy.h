// Information measures of the PSDF posterior (docs/nbv.md): how much one more observation of a voxel
// is expected to tell, in bits, for the Gaussian over its signed distance and the Beta over its
// inlier ratio (SPEC §7's Gaussian x Beta).
#pragma once
#include <vector>

namespace binfuse::nbv {

// Digamma psi(x) for x > 0 (recurrence to x >= 10, then the asymptotic series; |error| < 1e-12).
double digamma(double x);

// Differential entropy of Beta(a, b), nats: ln B(a, b) - (a-1) psi(a) - (b-1) psi(b) +
// (a+b-2) psi(a+b). 0 for Beta(1, 1) (the uniform, the largest), negative otherwise.
double beta_entropy(double a, double b);

// Expected entropy reduction of Beta(a, b), bits, by one more observation that is an inlier with
// probability pi: H(a, b) - [pi H(a+1, b) + (1-pi) H(a, b+1)]. With pi = a / (a + b), the Beta's
// own predictive probability, this is the mutual information of the voxel's inlier ratio and the
// observation, >= 0; another pi can make it negative (an outlier where the voxel is sure of inliers).
double beta_information_gain(double a, double b, double pi);

// Entropy reduction of a Gaussian of variance sigma2 by one observation of variance tau2, bits:
// 0.5 log2(1 + sigma2 / tau2).
double gaussian_information_gain(double sigma2, double tau2);

// beta_information_gain(a, b, a / (a + b)) tabulated over s = a + b (log-spaced, 2^-4 .. 2^14) and
// the mean m = a / s (0 .. 1), bilinear between nodes (relative error below 1 % where the gain is
// above 1e-4 bits; tests/nbv/entropy_test.cpp). The utility grid evaluates it once per voxel.
class BetaGainTable {
 public:
  BetaGainTable();
  double operator()(float a, float b) const;

 private:
  static constexpr int kSizeNodes = 145;   // 8 per octave over 18 octaves, + 1
  static constexpr int kMeanNodes = 129;
  std::vector<float> table_;  // [size node][mean node]
};

}  // namespace binfuse::nbv
