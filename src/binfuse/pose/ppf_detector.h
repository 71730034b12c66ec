// The PPF detector (SPEC §10.1, Drost et al. 2010): scene preprocessing, voting, pose clustering,
// scoring and ICP refinement.
//
//  1. Scene: optional crop box, voxel subsampling at tau_d (the model's distance step), PCA
//     normals over the k nearest subsampled points oriented towards `viewpoint` when the cloud has
//     none (or always, with recompute_normals: SPEC's "the same way for every input").
//  2. Voting: every reference_point_step-th scene point is a reference point; its partners are the
//     scene points within d (k-d tree radius search). Each pair's feature is looked up in the
//     model's table (its own bin and the nearer neighbour in each of the four feature dimensions,
//     feature_spread_fraction), and every model pair found votes for (model point, alpha) with
//     alpha = alpha_m - alpha_s (and the nearer neighbouring alpha bin, alpha_spread_fraction).
//     Accumulator cells with >= peak_ratio of the reference point's maximum give poses
//     T = T_s^-1 R_x(alpha) T_m (at most max_peaks_per_reference, the highest first).
//  3. Clustering (pose_clustering.h): greedy by votes within 0.1 d and 12 degrees; score = summed
//     votes; rotations averaged with sign-aligned quaternions. Then non-maximum suppression of
//     clusters whose centres are within suppression_ratio d of a better one.
//  4. Refinement: point-to-plane ICP (icp.h) of the scene points near each of the top
//     max_hypotheses clusters (the cropped input at icp_voxel_ratio d) against the model's dense
//     samples and exact normals.
// Parallel over reference points with oneTBB; each reference point's votes are computed alone, so
// the result is identical for any thread count.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "binfuse/core/point_cloud.h"
#include "binfuse/core/pose.h"
#include "binfuse/pose/icp.h"
#include "binfuse/pose/ppf_model.h"

namespace binfuse::pose {

struct PpfConfig {
  PpfModelConfig model;  // training (sampling_ratio 0.05, 30 angle bins)
  // Scene.
  std::optional<Eigen::AlignedBox3f> crop_box;  // scene frame, mm; none: the whole cloud
  bool recompute_normals = false;  // estimate normals even when the cloud has them
  int normal_neighbours = 10;      // k of the scene's PCA normals on the tau_d-subsampled cloud
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  // normals point towards it (camera centre)
  double scene_normal_cluster_deg = 30.0;  // as PpfModelConfig::normal_cluster_deg, for scene normals
  // VoxelSubsampleConfig::min_cluster_fraction for scene normals (only acts when the cloud's own
  // normals are used). 0 keeps every cluster, as the model does; docs/pose.md measures 0.2 on
  // fused meshes (3.5 x fewer scene points than 0, one part fewer found).
  double scene_min_cluster_fraction = 0.0;
  // Voting.
  int reference_point_step = 5;  // every 5th subsampled point is a reference point
  // Vote spreading to neighbouring bins (ppf_feature.h neighbour_keys): the neighbour whose
  // border lies within this fraction of a bin width also gets the vote; 0.5 = always the nearer
  // neighbour, 0 = no spreading. For the four feature dimensions and for alpha.
  float feature_spread_fraction = 0.25f;  // 0.5 costs 3x the voting time for little gain (docs/pose.md)
  float alpha_spread_fraction = 0.5f;
  double peak_ratio = 0.8;            // keep accumulator peaks >= 0.8 of the maximum
  int max_peaks_per_reference = 16;   // bound on the poses one reference point contributes
  // Clustering.
  double cluster_translation_ratio = 0.1;  // x d
  double cluster_rotation_deg = 12.0;
  // Output and refinement.
  // Non-maximum suppression after clustering: a cluster whose model centre lies within this x d
  // of a higher-scored kept one is dropped (two rigid parts cannot share a centre; for a
  // symmetric part the clusters of one instance differ only by a symmetry rotation, and without
  // this they fill the top-k). 0 = off, as in Drost et al.
  double suppression_ratio = 0.1;
  int max_hypotheses = 20;   // clusters kept (and refined), highest score first
  bool refine_icp = true;
  double icp_max_correspondence_ratio = 0.1;   // x d: IcpConfig::max_correspondence_mm
  double icp_min_correspondence_ratio = 0.02;  // x d: IcpConfig::min_correspondence_mm
  double icp_voxel_ratio = 0.01;  // x d: the scene cloud ICP matches (finer than tau_d: no voxel-mean bias)
  int icp_max_points = 1000;      // scene points near a hypothesis used by ICP (evenly strided)
  IcpConfig icp;  // iterations, shrink, convergence (the distances are set from the ratios above)
  void validate(const std::string& where) const;
};

struct PoseHypothesis {
  Pose T_scene_model = Pose::Identity();      // refined when ICP ran, else = T_unrefined
  Pose T_unrefined = Pose::Identity();        // clustered pose before ICP
  double score = 0.0;                         // summed votes of the cluster
  float votes = 0.0f;                         // votes of the cluster's best single pose
  int cluster_size = 0;
  bool refined = false;
  IcpResult icp;                              // when refined
};

struct PpfStats {
  size_t input_points = 0, cropped_points = 0, scene_points = 0, reference_points = 0;
  size_t pairs = 0, voted_poses = 0, clusters = 0;
  size_t votes = 0;  // model table entries visited (the voting's unit of work)
  size_t normals_estimated = 0;  // 0 when the input's normals were used
  double preprocess_s = 0.0, voting_s = 0.0, clustering_s = 0.0, icp_s = 0.0;
};

struct PpfDetection {
  std::vector<PoseHypothesis> hypotheses;  // by score, highest first
  PpfStats stats;
  PointCloud scene;  // the preprocessed (cropped, subsampled, oriented) scene
  std::vector<Eigen::Vector3f> icp_scene;  // the cropped input at icp_voxel_ratio d
};

// Crop, subsample and orient (step 1). Throws binfuse::Error naming `where` when nothing is left
// (empty scene, or everything outside the crop box) or when the scene's extent is far smaller
// than the model (below 0.1 d: units?).
// icp_scene (when not null) receives the cropped input subsampled at icp_voxel_ratio d.
PointCloud preprocess_scene(const PointCloud& scene, const PpfModel& model, const PpfConfig& config,
                            PpfStats& stats, const std::string& where = "scene",
                            std::vector<Eigen::Vector3f>* icp_scene = nullptr);

// Steps 1-4. Throws as preprocess_scene and for a bad config.
PpfDetection detect(const PpfModel& model, const PointCloud& scene, const PpfConfig& config = {},
                    const std::string& where = "scene");

}  // namespace binfuse::pose
