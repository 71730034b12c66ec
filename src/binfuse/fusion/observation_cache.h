// On-disk cache of observations (issue 6): the confidence, inlier probability and geometric sigma
// maps of a ROBI view are stored once, so repeated fusions of a scene (method comparisons,
// threshold sweeps) do not recompute them. An entry is keyed by the view's input files (path, size,
// modification time), the inlier model and every setting of ObservationConfig; a changed input
// gives a new key. The cache is an optimisation only: an unreadable or damaged entry is rebuilt
// (with a warning), never an error.
#pragma once

#include <filesystem>

#include "binfuse/fusion/observation.h"

namespace binfuse::fusion {

// Decodes an entry's bytes for a view of rows x cols pixels into its three maps; false when the
// bytes are not a whole entry of this version and size (magic, version, size, checksum), which
// the cache treats as damaged (rebuilt with a warning).
bool decode_observation_entry(const std::string& bytes, int rows, int cols, FloatImage& sigma_mm,
                              FloatImage& inlier_probability, FloatImage& confidence);

class ObservationCache {
 public:
  // Creates the folder when missing; Error naming it when that fails.
  explicit ObservationCache(std::filesystem::path dir);

  Observation get(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                  const ObservationConfig& config = {});

  size_t hits() const { return hits_; }
  size_t misses() const { return misses_; }
  // File of the entry for this view and settings (exists or not).
  std::filesystem::path entry_path(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                                   const ObservationConfig& config) const;

 private:
  std::filesystem::path dir_;
  size_t hits_ = 0, misses_ = 0;
};

}  // namespace binfuse::fusion
