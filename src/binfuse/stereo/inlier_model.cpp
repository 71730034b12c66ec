#include "binfuse/stereo/inlier_model.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::stereo {
namespace {

size_t idx(int i) { return static_cast<size_t>(i); }

void validate_config(const InlierModelConfig& c) {
  require(c.bins >= 2 && c.bins <= 4096, "histogram bins must be in 2..4096", "bins",
          "use e.g. 32 (the default)");
  require(std::isfinite(c.inlier_threshold_px) && c.inlier_threshold_px > 0.0,
          "inlier threshold must be positive", "inlier_threshold_px", "use e.g. 1 px (the default)");
  require(std::isfinite(c.smoothing_count) && c.smoothing_count >= 0.0,
          "smoothing count must be >= 0", "smoothing_count", "use 1 (add-one smoothing)");
}

void validate_density(const std::vector<double>& p, const std::string& name, const std::string& where) {
  require(p.size() >= 2, name + " needs at least 2 bins", where, "retrain the model");
  double total = 0.0;
  for (double v : p) {
    require(std::isfinite(v) && v >= 0.0, name + " has a negative or non-finite bin", where,
            "retrain the model");
    total += v;
  }
  require(std::abs(total - 1.0) < 1e-6, name + " does not sum to 1", where, "retrain the model");
}

}  // namespace

InlierHistogram::InlierHistogram(const InlierModelConfig& config) : config_(config) {
  validate_config(config);
  inliers_.assign(idx(config.bins), 0);
  outliers_.assign(idx(config.bins), 0);
}

int InlierHistogram::bin_of(float confidence) const {
  const double c = std::clamp(static_cast<double>(confidence), 0.0, 1.0);
  return std::min(config_.bins - 1, static_cast<int>(c * config_.bins));
}

void InlierHistogram::add(float confidence, bool inlier) {
  if (!std::isfinite(confidence)) return;
  (inlier ? inliers_ : outliers_)[idx(bin_of(confidence))] += 1;
}

void InlierHistogram::add_view(const FloatImage& confidence, const FloatImage& shift_error_px) {
  require(confidence.size() == shift_error_px.size(), "confidence and error maps differ in size",
          "training view", "pass the error map of the same view");
  for (int y = 0; y < confidence.rows; ++y)
    for (int x = 0; x < confidence.cols; ++x) {
      const float e = shift_error_px(y, x);
      if (!std::isfinite(e)) continue;
      add(confidence(y, x), std::abs(e) <= config_.inlier_threshold_px);
    }
}

void InlierHistogram::merge(const InlierHistogram& other) {
  require(other.config_.bins == config_.bins &&
              other.config_.inlier_threshold_px == config_.inlier_threshold_px,
          "histograms with different bins or labelling rule", "merge",
          "train all views with the same InlierModelConfig");
  for (size_t i = 0; i < inliers_.size(); ++i) {
    inliers_[i] += other.inliers_[i];
    outliers_[i] += other.outliers_[i];
  }
}

uint64_t InlierHistogram::total() const {
  uint64_t t = 0;
  for (size_t i = 0; i < inliers_.size(); ++i) t += inliers_[i] + outliers_[i];
  return t;
}

InlierModel InlierModel::train(const InlierHistogram& h, std::string trained_on) {
  uint64_t ni = 0, no = 0;
  for (size_t i = 0; i < h.inliers().size(); ++i) {
    ni += h.inliers()[i];
    no += h.outliers()[i];
  }
  require(ni > 0 && no > 0,
          "training data has " + std::to_string(ni) + " inliers and " + std::to_string(no) +
              " outliers; both are needed",
          "inlier model training", "train on more views, or views whose depth has errors");
  const double k = h.config().smoothing_count;
  const double bins = static_cast<double>(h.config().bins);
  InlierModel m;
  for (size_t i = 0; i < h.inliers().size(); ++i) {
    m.p_c_inlier_.push_back((static_cast<double>(h.inliers()[i]) + k) /
                            (static_cast<double>(ni) + k * bins));
    m.p_c_outlier_.push_back((static_cast<double>(h.outliers()[i]) + k) /
                             (static_cast<double>(no) + k * bins));
  }
  m.prior_inlier_ = static_cast<double>(ni) / static_cast<double>(ni + no);
  m.inlier_threshold_px_ = h.config().inlier_threshold_px;
  m.smoothing_count_ = k;
  m.inlier_count_ = ni;
  m.outlier_count_ = no;
  m.trained_on_ = std::move(trained_on);
  return m;
}

InlierModel InlierModel::from_densities(std::vector<double> p_c_inlier,
                                        std::vector<double> p_c_outlier, double prior_inlier,
                                        double inlier_threshold_px, std::string trained_on) {
  const std::string where = "inlier model";
  validate_density(p_c_inlier, "p(C|inlier)", where);
  validate_density(p_c_outlier, "p(C|outlier)", where);
  require(p_c_inlier.size() == p_c_outlier.size(), "p(C|inlier) and p(C|outlier) differ in bins",
          where, "retrain the model");
  require(std::isfinite(prior_inlier) && prior_inlier > 0.0 && prior_inlier < 1.0,
          "inlier prior must be in (0, 1)", where, "retrain the model");
  require(std::isfinite(inlier_threshold_px) && inlier_threshold_px > 0.0,
          "inlier threshold must be positive", where, "retrain the model");
  InlierModel m;
  m.p_c_inlier_ = std::move(p_c_inlier);
  m.p_c_outlier_ = std::move(p_c_outlier);
  m.prior_inlier_ = prior_inlier;
  m.inlier_threshold_px_ = inlier_threshold_px;
  m.trained_on_ = std::move(trained_on);
  return m;
}

double InlierModel::probability(double confidence) const {
  require(!p_c_inlier_.empty(), "inlier model is empty", "inlier model",
          "train or load a model first");
  if (std::isnan(confidence)) return std::nan("");
  const int n = bins();
  const double c = std::clamp(confidence, 0.0, 1.0);
  const size_t b = idx(std::min(n - 1, static_cast<int>(c * n)));
  const double num = p_c_inlier_[b] * prior_inlier_;
  const double den = num + p_c_outlier_[b] * (1.0 - prior_inlier_);
  // den = 0 only for a hand-built model with both densities 0 in this bin: fall back to the prior.
  return den > 0.0 ? num / den : prior_inlier_;
}

FloatImage InlierModel::probability_map(const FloatImage& confidence) const {
  require(!p_c_inlier_.empty(), "inlier model is empty", "inlier model",
          "train or load a model first");
  // pi depends on the bin only: one table of the same values probability() returns, so the map
  // costs a lookup per pixel (calling probability() per pixel built require()'s message strings
  // each time: 44 ms per 1280x1024 view).
  const int n = bins();
  std::vector<float> table(idx(n));
  for (int b = 0; b < n; ++b)
    table[idx(b)] = static_cast<float>(probability((b + 0.5) / n));
  FloatImage out(confidence.size());
  for (int y = 0; y < confidence.rows; ++y) {
    const float* in = confidence[y];
    float* o = out[y];
    for (int x = 0; x < confidence.cols; ++x) {
      const float c = in[x];
      if (std::isnan(c)) {
        o[x] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      // The bin exactly as probability() finds it (double clamp, then truncation).
      const double cc = std::clamp(static_cast<double>(c), 0.0, 1.0);
      o[x] = table[idx(std::min(n - 1, static_cast<int>(cc * n)))];
    }
  }
  return out;
}

std::string InlierModel::to_json() const {
  nlohmann::json j;
  j["format"] = "binfuse.inlier_model";
  j["version"] = 1;
  j["bins"] = bins();
  j["confidence_range"] = {0.0, 1.0};
  j["p_confidence_given_inlier"] = p_c_inlier_;
  j["p_confidence_given_outlier"] = p_c_outlier_;
  j["prior_inlier"] = prior_inlier_;
  j["labelling"] = {{"rule", "inlier when |shift(Z) - shift(Z_gt)| <= threshold_px"},
                    {"threshold_px", inlier_threshold_px_}};
  j["smoothing_count"] = smoothing_count_;
  j["training_pixels"] = {{"inliers", inlier_count_}, {"outliers", outlier_count_}};
  j["trained_on"] = trained_on_;
  return j.dump(2) + "\n";
}

InlierModel InlierModel::from_json(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("inlier model is not valid JSON: ") + e.what(), where,
                "pass a model written by `binfuse train-inlier-model`");
  }
  try {
    require(j.value("format", "") == "binfuse.inlier_model", "not a binfuse inlier model", where,
            "pass a model written by `binfuse train-inlier-model`");
    InlierModel m = from_densities(j.at("p_confidence_given_inlier").get<std::vector<double>>(),
                                   j.at("p_confidence_given_outlier").get<std::vector<double>>(),
                                   j.at("prior_inlier").get<double>(),
                                   j.at("labelling").at("threshold_px").get<double>(),
                                   j.value("trained_on", std::string{}));
    require(m.bins() == j.at("bins").get<int>(), "bins does not match the histograms", where,
            "retrain the model");
    m.smoothing_count_ = j.value("smoothing_count", 1.0);
    if (j.contains("training_pixels")) {
      m.inlier_count_ = j["training_pixels"].value("inliers", uint64_t{0});
      m.outlier_count_ = j["training_pixels"].value("outliers", uint64_t{0});
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("inlier model lacks a key or has a wrong type: ") + e.what(), where,
                "pass a model written by `binfuse train-inlier-model`");
  } catch (const Error& e) {
    throw Error(e.problem(), where, e.fix());
  }
}

void InlierModel::save(const std::filesystem::path& path) const {
  // Atomic, and a folder or a path under a file is named as such (F12), not as a failed rename.
  io::write_bytes_atomically(path, to_json());
}

InlierModel InlierModel::load(const std::filesystem::path& path) {
  std::error_code ec;
  require(std::filesystem::is_regular_file(path, ec), "cannot open the inlier model", path.string(),
          "pass an existing model JSON (binfuse train-inlier-model writes one)");
  return from_json(io::read_file_bytes(path, "the inlier model"), path.string());
}

}  // namespace binfuse::stereo
