// The PPF model description (SPEC §10.1, Drost et al. 2010): surface samples with normals at
// spacing tau_d = 0.05 d, and a hash table from the quantised feature of every ordered sample
// pair closer than d to (model reference point, alpha_m). The table is dense (one bucket per
// possible key, 21 x 30^3 for the defaults) in CSR form, so a lookup is two array reads.
// A trained model is saved to a versioned, checksummed binary file and loaded back.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/core/point_cloud.h"
#include "binfuse/pose/ppf_feature.h"

namespace binfuse::pose {

struct PpfModelConfig {
  double sampling_ratio = 0.05;  // tau_d / d: sample spacing and distance step (SPEC §10.1)
  int angle_bins = 30;           // 12 degree feature and alpha bins (SPEC §10.1)
  // Samples of one tau_d voxel whose normals differ by more than this stay separate points
  // (both faces of a thin sheet part), degrees.
  double normal_cluster_deg = 30.0;
  // A mesh is first sampled at tau_d / this, then voxel-subsampled at tau_d.
  double mesh_oversampling = 4.0;
  // k of the PCA normals when a model cloud comes without normals (oriented away from the
  // model's centroid, which is right for convex-ish parts; see docs/pose.md).
  int model_normal_neighbours = 16;
  // Leave out pairs whose feature is coplanar (angle(n1, n2) in the first bin, both normals in
  // the bin of 90 degrees to d): on the flat faces of a part they are the largest buckets by far,
  // and every pair of the bin's floor and walls matches them, so they cost most of the voting
  // time while fixing only 3 of the 6 degrees of freedom. Not in Drost et al.; docs/pose.md
  // measures the effect. false = every pair, as the paper.
  bool skip_coplanar_pairs = true;
  // Leave out pairs whose normals differ by more than this (degrees): both points of such a pair
  // face one camera only when each is seen at more than (this / 2) from its normal, beyond the
  // incidence the sensor still returns depth at (SPEC §11: the pattern is lost below about 30
  // degrees to the surface). On parts with two parallel faces (a gear's sides) these are the
  // largest buckets. 180 = keep every pair, as the paper.
  double max_pair_normal_angle_deg = 150.0;
  // Dense samples for ICP (the model side of the point-to-plane refinement), spacing x d.
  double icp_sampling_ratio = 0.01;
  // Memory of the pair table while it is built, MB (10^6 bytes): training holds a key and an angle
  // for each of the n (n - 1) ordered pairs of the n voting samples, then the table's entries,
  // 16 bytes per ordered pair at most. n grows as 1 / sampling_ratio^2 (the benchmark's parts: 462
  // to 1 738 samples at 0.05; a compact 50 mm tetrahedron at 0.005: 38 795 samples, 24 GB), so a
  // model whose table would exceed this is refused before anything is allocated, naming a ratio
  // that fits. 4096 MB: about 16 000 samples.
  double max_pair_table_mb = 4096.0;
  // Sets the voting samples' ratio; the ICP's samples follow a finer one (validate wants them at
  // least as dense), so every ratio validate accepts can be set alone, as --sampling-ratio and the
  // Python module's sampling_ratio do. The ICP's ratio is only ever lowered (a coarser voting ratio
  // set afterwards keeps it). A ratio validate refuses is kept, to be refused there.
  void set_sampling_ratio(double ratio) {
    sampling_ratio = ratio;
    if (ratio >= 0.001 && ratio < icp_sampling_ratio) icp_sampling_ratio = ratio;  // false for NaN
  }
  void validate(const std::string& where) const;
};

// One hash table entry: the pair's reference model point and its planar angle alpha_m.
struct PpfEntry {
  uint32_t model_point = 0;
  float alpha = 0.0f;
};

struct PpfModel {
  double diameter_mm = 0.0;   // largest distance between two model vertices (SPEC §10.1)
  PpfQuantisation quantisation;
  PpfModelConfig config;      // what it was trained with
  uint64_t source_hash = 0;   // caller's fingerprint of the model file (0: none), for caching
  std::vector<Eigen::Vector3f> points;   // samples, model frame, mm
  std::vector<Eigen::Vector3f> normals;  // unit, one per sample
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  // of the samples
  double radius_mm = 0.0;  // largest distance of a dense sample from the centroid
  std::vector<Eigen::Vector3f> icp_points;   // dense samples (icp_sampling_ratio), model frame
  std::vector<Eigen::Vector3f> icp_normals;  // their unit normals
  std::vector<uint32_t> offsets;  // key_count + 1: bucket k is entries[offsets[k], offsets[k+1])
  std::vector<PpfEntry> entries;  // sorted by (key, reference point, partner)

  std::span<const PpfEntry> bucket(uint32_t key) const {
    return {entries.data() + offsets[key], entries.data() + offsets[key + 1]};
  }
  size_t pair_count() const { return entries.size(); }
};

// The most bytes the pair table of n voting samples takes while it is built (16 per ordered pair).
inline double pair_table_bytes(size_t samples) {
  const auto n = static_cast<double>(samples);
  return n * (n > 0.0 ? n - 1.0 : 0.0) * 16.0;
}

// Trains from a mesh: diameter from its vertices, samples by sample_mesh_surface + voxel
// subsampling, normals from the triangle winding. Parallel (oneTBB), identical for any thread
// count. Throws binfuse::Error naming `where` for an empty or degenerate model, and naming
// `config_where`.<field> (the caller's name of the config, as PpfConfig::validate names it: a CLI
// maps it to its flag) for a bad config, and `config_where`.sampling_ratio when the samples' pair
// table would exceed config.max_pair_table_mb or 2^32 - 1 pairs.
PpfModel train_ppf_model(const Mesh& mesh, const PpfModelConfig& config = {},
                         const std::string& where = "model",
                         const std::string& config_where = "PPF config.model");
// Trains from a cloud (points in mm; normals estimated by PCA when absent): diameter from its
// points, voxel-subsampled at tau_d.
PpfModel train_ppf_model(const PointCloud& cloud, const PpfModelConfig& config = {},
                         const std::string& where = "model",
                         const std::string& config_where = "PPF config.model");

// Model file: "BFPPF" magic, format version, the fields above, FNV-1a checksum of everything
// before it. Written atomically.
inline constexpr uint32_t kPpfModelFileVersion = 1;
void save_ppf_model(const std::filesystem::path& path, const PpfModel& model);
// Throws binfuse::Error naming the file for a missing, truncated, corrupt (checksum), foreign
// (magic) or other-version file; the fix is to retrain (delete the file).
PpfModel load_ppf_model(const std::filesystem::path& path);

}  // namespace binfuse::pose
