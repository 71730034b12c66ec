// The match model of view planning (docs/nbv.md): the chance that the active stereo sensor measures
// a surface point correctly, given two angles of the view's geometry at the point:
//   incidence  the angle between the surface normal and the ray to the left camera (grazing views
//              spread the projector's dots and the cameras' footprints);
//   specular   the angle between the projector's ray mirrored about the normal and the ray to the
//              nearer camera (0 = the camera looks into the mirror lobe of the projector: on glossy
//              parts the dots drown in the highlight, or only one camera sees it).
// It is a table of counts over 10-degree bins of both angles, learned from the train split's
// observations against the truth (eval/match_model_training.h): p = (good + m p0) / (total + m) with
// p0 the overall rate and m = smoothing_count. Visibility to the right camera and the projector is
// not part of it (the utility checks those by ray casting), and the training counts only points that
// all three eyes see.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace binfuse::nbv {

struct MatchGeometry {
  double incidence_deg = 0.0;  // [0, 90]
  double specular_deg = 0.0;   // [0, 180]
};

// The two angles at surface point p (normal n, either orientation: it is turned to the left camera)
// for a sensor with these centres (world mm).
MatchGeometry match_geometry(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& left,
                             const Eigen::Vector3d& right, const Eigen::Vector3d& projector);

struct MatchModelConfig {
  double bin_deg = 10.0;          // both angles, so 9 x 18 bins at 10 degrees
  double smoothing_count = 4.0;   // m: a bin with few samples leans on the overall rate
  double good_tolerance_mm = 1.0; // training: a pixel is good when its depth is within this of the truth
  void validate() const;          // Error naming the field
};

class MatchModel {
 public:
  explicit MatchModel(const MatchModelConfig& config = {});
  // One training point (angles of the true surface, good = measured within tolerance).
  void add(const MatchGeometry& g, bool good);
  void merge(const MatchModel& other);
  // The smoothed chance of a good match; the overall rate for an empty bin; 1 when nothing was added.
  double probability(const MatchGeometry& g) const;
  double overall_rate() const;  // p0 (1 when empty)
  uint64_t samples() const;
  int incidence_bins() const { return incidence_bins_; }
  int specular_bins() const { return specular_bins_; }
  const std::vector<uint64_t>& good() const { return good_; }
  const std::vector<uint64_t>& total() const { return total_; }
  const MatchModelConfig& config() const { return config_; }
  std::string trained_on;  // provenance, free text

  // JSON {"kind": "binfuse match model", "bin_deg", "smoothing_count", "good_tolerance_mm",
  // "incidence_bins", "specular_bins", "good", "total", "trained_on"}; from_json throws
  // binfuse::Error naming `where` for a wrong kind, sizes or counts (good > total).
  nlohmann::json to_json() const;
  static MatchModel from_json(const nlohmann::json& j, const std::string& where);
  void save(const std::filesystem::path& path) const;  // atomic write
  static MatchModel load(const std::filesystem::path& path);
  // The model learned on the benchmark's train split, built into the library (docs/nbv.md says on
  // what and how); an empty path in the configs means this one.
  static const MatchModel& built_in();

 private:
  size_t index(const MatchGeometry& g) const;
  MatchModelConfig config_;
  int incidence_bins_ = 9, specular_bins_ = 18;
  std::vector<uint64_t> good_, total_;
};

}  // namespace binfuse::nbv
