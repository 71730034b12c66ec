#include "binfuse/nbv/match_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"

namespace binfuse::nbv {

namespace {
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
double angle_deg(double cosine) { return std::acos(std::clamp(cosine, -1.0, 1.0)) * kDegPerRad; }
constexpr const char* kKind = "binfuse match model";
}  // namespace

MatchGeometry match_geometry(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& left,
                             const Eigen::Vector3d& right, const Eigen::Vector3d& projector) {
  MatchGeometry g;
  const Eigen::Vector3d to_left = (left - p).normalized();
  Eigen::Vector3d normal = n.normalized();
  if (normal.dot(to_left) < 0.0) normal = -normal;
  g.incidence_deg = angle_deg(normal.dot(to_left));
  const Eigen::Vector3d in = (p - projector).normalized();
  const Eigen::Vector3d mirrored = in - 2.0 * in.dot(normal) * normal;
  const double to_right_cos = mirrored.dot((right - p).normalized());
  g.specular_deg = angle_deg(std::max(mirrored.dot(to_left), to_right_cos));
  return g;
}

void MatchModelConfig::validate() const {
  require(std::isfinite(bin_deg) && bin_deg >= 1.0 && bin_deg <= 90.0, "the angle bin must be in [1, 90] degrees",
          "match model bin_deg", "use e.g. 10");
  require(std::isfinite(smoothing_count) && smoothing_count >= 0.0, "the smoothing count must be >= 0",
          "match model smoothing_count", "use e.g. 4");
  require(std::isfinite(good_tolerance_mm) && good_tolerance_mm > 0.0, "the good-match tolerance must be > 0 mm",
          "match model good_tolerance_mm", "use e.g. 1 (two voxels at 0.5 mm)");
}

MatchModel::MatchModel(const MatchModelConfig& config) : config_(config) {
  config_.validate();
  incidence_bins_ = static_cast<int>(std::ceil(90.0 / config_.bin_deg - 1e-9));
  specular_bins_ = static_cast<int>(std::ceil(180.0 / config_.bin_deg - 1e-9));
  good_.assign(static_cast<size_t>(incidence_bins_) * static_cast<size_t>(specular_bins_), 0);
  total_ = good_;
}

size_t MatchModel::index(const MatchGeometry& g) const {
  const int i = std::clamp(static_cast<int>(g.incidence_deg / config_.bin_deg), 0, incidence_bins_ - 1);
  const int j = std::clamp(static_cast<int>(g.specular_deg / config_.bin_deg), 0, specular_bins_ - 1);
  return static_cast<size_t>(i) * static_cast<size_t>(specular_bins_) + static_cast<size_t>(j);
}

void MatchModel::add(const MatchGeometry& g, bool good) {
  if (!std::isfinite(g.incidence_deg) || !std::isfinite(g.specular_deg)) return;
  const size_t k = index(g);
  ++total_[k];
  good_[k] += good ? 1 : 0;
}

void MatchModel::merge(const MatchModel& other) {
  require(other.good_.size() == good_.size() && other.config_.bin_deg == config_.bin_deg,
          "cannot merge match models with different bins", "match model", "train both with the same bin_deg");
  for (size_t k = 0; k < good_.size(); ++k) {
    good_[k] += other.good_[k];
    total_[k] += other.total_[k];
  }
}

uint64_t MatchModel::samples() const { return std::accumulate(total_.begin(), total_.end(), uint64_t{0}); }

double MatchModel::overall_rate() const {
  const uint64_t n = samples();
  if (n == 0) return 1.0;
  return static_cast<double>(std::accumulate(good_.begin(), good_.end(), uint64_t{0})) / static_cast<double>(n);
}

double MatchModel::probability(const MatchGeometry& g) const {
  const double p0 = overall_rate();
  if (!std::isfinite(g.incidence_deg) || !std::isfinite(g.specular_deg)) return p0;
  const size_t k = index(g);
  const double m = config_.smoothing_count;
  const auto total = static_cast<double>(total_[k]);
  if (total + m <= 0.0) return p0;
  return (static_cast<double>(good_[k]) + m * p0) / (total + m);
}

nlohmann::json MatchModel::to_json() const {
  return {{"kind", kKind},
          {"bin_deg", config_.bin_deg},
          {"smoothing_count", config_.smoothing_count},
          {"good_tolerance_mm", config_.good_tolerance_mm},
          {"incidence_bins", incidence_bins_},
          {"specular_bins", specular_bins_},
          {"good", good_},
          {"total", total_},
          {"trained_on", trained_on}};
}

MatchModel MatchModel::from_json(const nlohmann::json& j, const std::string& where) {
  require(j.is_object() && j.value("kind", std::string()) == kKind,
          "not a match model (no \"kind\": \"binfuse match model\")", where,
          "pass a file written by binfuse (MatchModel::save / bench-nbv's train phase)");
  try {
    MatchModelConfig c;
    c.bin_deg = j.at("bin_deg").get<double>();
    c.smoothing_count = j.at("smoothing_count").get<double>();
    c.good_tolerance_mm = j.at("good_tolerance_mm").get<double>();
    MatchModel m(c);
    const auto good = j.at("good").get<std::vector<uint64_t>>();
    const auto total = j.at("total").get<std::vector<uint64_t>>();
    require(j.at("incidence_bins").get<int>() == m.incidence_bins_ && j.at("specular_bins").get<int>() == m.specular_bins_ &&
                good.size() == m.good_.size() && total.size() == m.total_.size(),
            "the bin counts do not fit bin_deg", where, "rewrite the model with binfuse");
    for (size_t k = 0; k < good.size(); ++k)
      require(good[k] <= total[k], "bin " + std::to_string(k) + " has more good samples than samples", where,
              "rewrite the model with binfuse");
    m.good_ = good;
    m.total_ = total;
    m.trained_on = j.value("trained_on", std::string());
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("malformed match model: ") + e.what(), where, "rewrite the model with binfuse");
  }
}

void MatchModel::save(const std::filesystem::path& path) const {
  io::write_bytes_atomically(path, to_json().dump(1) + "\n");
}

MatchModel MatchModel::load(const std::filesystem::path& path) {
  return from_json(io::read_json_file(path), path.string());
}

}  // namespace binfuse::nbv
