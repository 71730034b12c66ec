// Evaluation of confidence measures (issue 4 item 5; Hu & Mordohai 2012's protocol):
// sparsification curves, their area under the curve (AUC), the optimal AUC from the true errors,
// and how confidence relates to the disparity error (the paper's Fig. 3b).
//
// Sparsification: sort the pixels by confidence (highest first); for kept fractions
// p = 1/steps, 2/steps, ..., 1 the error rate of the kept pixels (error > threshold). Ties in
// confidence are broken "on average": a tie group cut by the kept fraction contributes its mean
// error rate, so the curve is the expectation over random tie orders and a constant confidence
// gives the flat curve of random ordering. AUC is the mean of the curve over those p (Riemann sum
// on the same grid for every measure); random ordering has AUC = the error rate of all pixels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/stereo/confidence.h"

namespace binfuse::stereo {

struct SparsificationConfig {
  int steps = 20;                   // 5 % steps, as Hu & Mordohai
  double error_threshold_px = 1.0;  // a pixel is wrong when |shift error| > this
};

struct SparsificationCurve {
  std::vector<double> kept_fraction;  // ascending, last = 1
  std::vector<double> error_rate;     // of the kept pixels
  double auc = 0.0;
};

// Curve of per-sample confidences and wrong/right labels (same length).
SparsificationCurve sparsification_curve(const std::vector<float>& confidence,
                                         const std::vector<uint8_t>& wrong, int steps);

struct SparsificationResult {
  long pixels = 0;              // pixels evaluated
  double error_rate = 0.0;      // of all of them (= AUC of random ordering)
  SparsificationCurve curve;    // by confidence
  SparsificationCurve optimal;  // by the true errors (all right pixels first)
  // Closed form of the optimal AUC for continuous p: eps + (1 - eps) ln(1 - eps).
  double optimal_auc_continuous = 0.0;
};

// Pixels where mask != 0 (empty mask = all), confidence is finite and abs_shift_error_px is
// finite (NaN = no ground truth) take part.
SparsificationResult evaluate_sparsification(const FloatImage& confidence,
                                             const FloatImage& abs_shift_error_px,
                                             const cv::Mat_<uint8_t>& mask,
                                             const SparsificationConfig& config);

// Pixels where every map is finite (so that measures are compared on the same pixels).
cv::Mat_<uint8_t> common_valid_pixels(const std::vector<FloatImage>& maps);

// Confidence vs error (Fig. 3b): per confidence bin over [0, 1] the number of pixels, their mean
// absolute shift error and error rate; and Spearman's rank correlation of confidence and error.
struct ConfidenceErrorRelation {
  std::vector<double> bin_lower;       // confidence bin lower edges
  std::vector<long> count;
  std::vector<double> mean_abs_error_px;
  std::vector<double> error_rate;
  double spearman = 0.0;
};
ConfidenceErrorRelation confidence_error_relation(const FloatImage& confidence,
                                                  const FloatImage& abs_shift_error_px,
                                                  const cv::Mat_<uint8_t>& mask, int bins,
                                                  double error_threshold_px);

// |assigned - true| in px; NaN where either is missing (not finite).
FloatImage shift_error(const FloatImage& assigned_shifts, const FloatImage& true_shifts);

// All measures of ConfidenceMaps (C, C_MLM, NCC alone, left-right consistency when computed)
// evaluated on the same pixels: those where every measure and the error are finite.
struct MeasureEvaluation {
  std::string name;  // "confidence", "mlm", "ncc", "left_right"
  SparsificationResult sparsification;
  ConfidenceErrorRelation relation;
};
struct ConfidenceEvaluation {
  long pixels = 0;
  double error_rate = 0.0;   // = AUC of random ordering
  double optimal_auc = 0.0;  // on the same grid
  std::vector<MeasureEvaluation> measures;
  const MeasureEvaluation& measure(const std::string& name) const;  // Error when absent
  std::string to_json() const;  // curves, AUCs, relation bins
};
// `mask` (optional, same size) restricts the pixels further, e.g. to one material.
ConfidenceEvaluation evaluate_confidence_maps(const ConfidenceMaps& maps,
                                              const FloatImage& assigned_shifts,
                                              const FloatImage& true_shifts,
                                              const SparsificationConfig& config,
                                              const cv::Mat_<uint8_t>& mask = {});

}  // namespace binfuse::stereo
