#include "binfuse/stereo/sparsification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>

#include "binfuse/core/error.h"

namespace binfuse::stereo {
namespace {

size_t idx(long i) { return static_cast<size_t>(i); }

// Average ranks (1-based) with ties sharing their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && v[order[j]] == v[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + 1 + j);
    for (size_t k = i; k < j; ++k) r[order[k]] = mean_rank;
    i = j;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

bool use(const cv::Mat_<uint8_t>& mask, int y, int x) { return mask.empty() || mask(y, x) != 0; }

}  // namespace

SparsificationCurve sparsification_curve(const std::vector<float>& confidence,
                                         const std::vector<uint8_t>& wrong, int steps) {
  require(confidence.size() == wrong.size(), "confidence and labels differ in length",
          "sparsification", "pass one label per confidence");
  require(steps >= 1 && steps <= 100000, "sparsification steps must be in 1..100000", "steps",
          "use e.g. 20 (5 % steps)");
  require(!confidence.empty(), "no pixels to evaluate", "sparsification",
          "check that confidence and ground truth overlap");
  const size_t n = confidence.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return confidence[a] > confidence[b]; });
  // Tie groups [start, end) and the cumulative wrong count at each group start.
  std::vector<size_t> group_start, group_end;
  std::vector<double> wrong_before, group_wrong;
  double cumulative = 0.0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    double w = 0.0;
    while (j < n && confidence[order[j]] == confidence[order[i]]) w += wrong[order[j++]] ? 1.0 : 0.0;
    group_start.push_back(i);
    group_end.push_back(j);
    wrong_before.push_back(cumulative);
    group_wrong.push_back(w);
    cumulative += w;
    i = j;
  }
  SparsificationCurve curve;
  size_t g = 0;
  for (int step = 1; step <= steps; ++step) {
    const double p = static_cast<double>(step) / steps;
    const size_t kept = std::max<size_t>(1, static_cast<size_t>(std::llround(p * static_cast<double>(n))));
    while (group_end[g] < kept) ++g;
    const double in_group = static_cast<double>(kept - group_start[g]);
    const double errors = wrong_before[g] + group_wrong[g] * in_group /
                                                static_cast<double>(group_end[g] - group_start[g]);
    curve.kept_fraction.push_back(p);
    curve.error_rate.push_back(errors / static_cast<double>(kept));
  }
  curve.auc = std::accumulate(curve.error_rate.begin(), curve.error_rate.end(), 0.0) / steps;
  return curve;
}

SparsificationResult evaluate_sparsification(const FloatImage& confidence,
                                             const FloatImage& abs_shift_error_px,
                                             const cv::Mat_<uint8_t>& mask,
                                             const SparsificationConfig& config) {
  require(confidence.size() == abs_shift_error_px.size() &&
              (mask.empty() || mask.size() == confidence.size()),
          "confidence, error and mask maps differ in size", "sparsification",
          "pass maps of the same view");
  std::vector<float> c;
  std::vector<uint8_t> wrong;
  for (int y = 0; y < confidence.rows; ++y)
    for (int x = 0; x < confidence.cols; ++x) {
      const float v = confidence(y, x), e = abs_shift_error_px(y, x);
      if (!use(mask, y, x) || !std::isfinite(v) || !std::isfinite(e)) continue;
      c.push_back(v);
      wrong.push_back(std::abs(e) > config.error_threshold_px ? 1 : 0);
    }
  SparsificationResult r;
  r.pixels = static_cast<long>(c.size());
  r.curve = sparsification_curve(c, wrong, config.steps);
  std::vector<float> truth(wrong.size());
  for (size_t i = 0; i < wrong.size(); ++i) truth[i] = wrong[i] ? 0.0f : 1.0f;
  r.optimal = sparsification_curve(truth, wrong, config.steps);
  r.error_rate = r.curve.error_rate.back();
  const double eps = r.error_rate;
  r.optimal_auc_continuous = eps >= 1.0 ? 1.0 : eps + (1.0 - eps) * std::log1p(-eps);
  return r;
}

cv::Mat_<uint8_t> common_valid_pixels(const std::vector<FloatImage>& maps) {
  require(!maps.empty(), "no maps given", "common_valid_pixels", "pass at least one map");
  cv::Mat_<uint8_t> mask(maps[0].size(), uint8_t{1});
  for (const auto& m : maps) {
    require(m.size() == mask.size(), "maps differ in size", "common_valid_pixels",
            "pass maps of the same view");
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        if (!std::isfinite(m(y, x))) mask(y, x) = 0;
  }
  return mask;
}

ConfidenceErrorRelation confidence_error_relation(const FloatImage& confidence,
                                                  const FloatImage& abs_shift_error_px,
                                                  const cv::Mat_<uint8_t>& mask, int bins,
                                                  double error_threshold_px) {
  require(bins >= 1 && bins <= 1000, "bins must be in 1..1000", "bins", "use e.g. 10");
  require(confidence.size() == abs_shift_error_px.size(), "confidence and error maps differ in size",
          "confidence_error_relation", "pass maps of the same view");
  ConfidenceErrorRelation r;
  r.count.assign(idx(bins), 0);
  r.mean_abs_error_px.assign(idx(bins), 0.0);
  r.error_rate.assign(idx(bins), 0.0);
  for (int b = 0; b < bins; ++b) r.bin_lower.push_back(static_cast<double>(b) / bins);
  std::vector<double> cs, es;
  for (int y = 0; y < confidence.rows; ++y)
    for (int x = 0; x < confidence.cols; ++x) {
      const float v = confidence(y, x), e = std::abs(abs_shift_error_px(y, x));
      if (!use(mask, y, x) || !std::isfinite(v) || !std::isfinite(e)) continue;
      const size_t b = idx(std::min(bins - 1, static_cast<int>(std::clamp(static_cast<double>(v), 0.0, 1.0) * bins)));
      r.count[b] += 1;
      r.mean_abs_error_px[b] += e;
      r.error_rate[b] += e > error_threshold_px ? 1.0 : 0.0;
      cs.push_back(v);
      es.push_back(e);
    }
  for (size_t b = 0; b < r.count.size(); ++b)
    if (r.count[b] > 0) {
      r.mean_abs_error_px[b] /= static_cast<double>(r.count[b]);
      r.error_rate[b] /= static_cast<double>(r.count[b]);
    }
  if (cs.size() >= 2) r.spearman = pearson(ranks(cs), ranks(es));
  return r;
}

FloatImage shift_error(const FloatImage& assigned_shifts, const FloatImage& true_shifts) {
  require(assigned_shifts.size() == true_shifts.size(),
          "disparity map is " + std::to_string(assigned_shifts.cols) + "x" +
              std::to_string(assigned_shifts.rows) + " but the ground truth is " +
              std::to_string(true_shifts.cols) + "x" + std::to_string(true_shifts.rows),
          "ground truth", "pass the ground truth of the same view");
  FloatImage e(assigned_shifts.size());
  for (int y = 0; y < e.rows; ++y)
    for (int x = 0; x < e.cols; ++x) {
      const float a = assigned_shifts(y, x), t = true_shifts(y, x);
      e(y, x) = std::isfinite(a) && std::isfinite(t) ? std::abs(a - t)
                                                     : std::numeric_limits<float>::quiet_NaN();
    }
  return e;
}

const MeasureEvaluation& ConfidenceEvaluation::measure(const std::string& name) const {
  for (const auto& m : measures)
    if (m.name == name) return m;
  throw Error("no measure named " + name, "confidence evaluation",
              "use confidence, mlm, ncc or left_right (the latter when computed)");
}

ConfidenceEvaluation evaluate_confidence_maps(const ConfidenceMaps& maps,
                                              const FloatImage& assigned_shifts,
                                              const FloatImage& true_shifts,
                                              const SparsificationConfig& config,
                                              const cv::Mat_<uint8_t>& extra_mask) {
  const FloatImage error = shift_error(assigned_shifts, true_shifts);
  std::vector<std::pair<std::string, FloatImage>> named = {
      {"confidence", maps.confidence}, {"mlm", maps.mlm}, {"ncc", maps.ncc}};
  if (!maps.left_right.empty()) named.emplace_back("left_right", maps.left_right);
  std::vector<FloatImage> all = {error};
  for (const auto& [name, map] : named) all.push_back(map);
  cv::Mat_<uint8_t> mask = common_valid_pixels(all);
  if (!extra_mask.empty()) {
    require(extra_mask.size() == mask.size(), "mask does not fit the maps", "confidence evaluation",
            "pass a mask of the same view");
    cv::Mat keep = extra_mask != 0;
    cv::bitwise_and(mask, keep, mask);
  }
  ConfidenceEvaluation out;
  for (const auto& [name, map] : named) {
    MeasureEvaluation m;
    m.name = name;
    m.sparsification = evaluate_sparsification(map, error, mask, config);
    if (name != "left_right")  // its values are -|px| differences, not in [0, 1]
      m.relation = confidence_error_relation(map, error, mask, 10, config.error_threshold_px);
    out.measures.push_back(std::move(m));
  }
  out.pixels = out.measures.front().sparsification.pixels;
  out.error_rate = out.measures.front().sparsification.error_rate;
  out.optimal_auc = out.measures.front().sparsification.optimal.auc;
  return out;
}

std::string ConfidenceEvaluation::to_json() const {
  nlohmann::json j;
  j["pixels"] = pixels;
  j["error_rate"] = error_rate;
  j["random_auc"] = error_rate;
  j["optimal_auc"] = optimal_auc;
  for (const auto& m : measures) {
    nlohmann::json e;
    e["auc"] = m.sparsification.curve.auc;
    e["kept_fraction"] = m.sparsification.curve.kept_fraction;
    e["error_rate"] = m.sparsification.curve.error_rate;
    if (!m.relation.count.empty()) {
      e["relation"] = {{"bin_lower", m.relation.bin_lower},
                       {"count", m.relation.count},
                       {"mean_abs_error_px", m.relation.mean_abs_error_px},
                       {"error_rate", m.relation.error_rate},
                       {"spearman", m.relation.spearman}};
    }
    j["measures"][m.name] = e;
  }
  return j.dump(2) + "\n";
}

}  // namespace binfuse::stereo
