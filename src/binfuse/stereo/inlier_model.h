// Confidence -> inlier probability (SPEC §4, paper eq. 15 after Pfeiffer et al. 2013):
//   pi = p(i|C) = p(C|i) p(i) / (p(C|i) p(i) + p(C|o) (1 - p(i))).
// p(C|i) and p(C|o) are histograms over [0, 1] (default 32 bins, add-one smoothing), p(i) the
// inlier fraction of the training pixels. Labels: a pixel is an inlier when its shift error
// |s(Z) - s(Z_gt)| is <= inlier_threshold_px; pixels without ground truth are skipped.
// The model is a small JSON file carrying its provenance (what it was trained on).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/core/image.h"

namespace binfuse::stereo {

struct InlierModelConfig {
  int bins = 32;                     // histogram bins over confidence [0, 1]
  double inlier_threshold_px = 1.0;  // labelling rule: inlier when |shift error| <= this
  double smoothing_count = 1.0;      // add-k smoothing per bin (1 = add-one)
};

// Counts of labelled pixels per confidence bin; accumulate over any number of views.
class InlierHistogram {
 public:
  explicit InlierHistogram(const InlierModelConfig& config = {});
  // One labelled sample; NaN confidence is ignored.
  void add(float confidence, bool inlier);
  // Every pixel with finite confidence and finite shift error (NaN = no ground truth) counts.
  void add_view(const FloatImage& confidence, const FloatImage& shift_error_px);
  void merge(const InlierHistogram& other);
  int bin_of(float confidence) const;
  const std::vector<uint64_t>& inliers() const { return inliers_; }
  const std::vector<uint64_t>& outliers() const { return outliers_; }
  uint64_t total() const;
  const InlierModelConfig& config() const { return config_; }

 private:
  InlierModelConfig config_;
  std::vector<uint64_t> inliers_, outliers_;
};

class InlierModel {
 public:
  InlierModel() = default;
  // Throws binfuse::Error when the histogram holds no inlier or no outlier.
  static InlierModel train(const InlierHistogram& histogram, std::string trained_on);

  // pi = p(i|C) (C clamped to [0, 1]); NaN for NaN.
  double probability(double confidence) const;
  FloatImage probability_map(const FloatImage& confidence) const;

  int bins() const { return static_cast<int>(p_c_inlier_.size()); }
  double prior_inlier() const { return prior_inlier_; }
  const std::vector<double>& p_confidence_given_inlier() const { return p_c_inlier_; }
  const std::vector<double>& p_confidence_given_outlier() const { return p_c_outlier_; }
  double inlier_threshold_px() const { return inlier_threshold_px_; }
  const std::string& trained_on() const { return trained_on_; }

  // Built from already normalised densities (hand-built models, tests); validates them.
  static InlierModel from_densities(std::vector<double> p_c_inlier, std::vector<double> p_c_outlier,
                                    double prior_inlier, double inlier_threshold_px,
                                    std::string trained_on);

  // The model that ships with binfuse (default_inlier_model.cpp): trained on the simulator's
  // training split; its provenance is in trained_on() and docs/confidence.md.
  static InlierModel builtin_default();

  std::string to_json() const;
  static InlierModel from_json(const std::string& text, const std::string& where);
  void save(const std::filesystem::path& path) const;  // atomic (temp file + rename)
  static InlierModel load(const std::filesystem::path& path);

 private:
  std::vector<double> p_c_inlier_, p_c_outlier_;  // per-bin probability masses (sum 1)
  double prior_inlier_ = 0.5;
  double inlier_threshold_px_ = 1.0;
  double smoothing_count_ = 1.0;
  uint64_t inlier_count_ = 0, outlier_count_ = 0;
  std::string trained_on_;
};

}  // namespace binfuse::stereo
