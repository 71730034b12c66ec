// Pose clustering of the PPF detector (SPEC §10.1, Drost et al. 2010 §3.4): the voted poses are
// taken greedily in order of their votes; a pose joins the first (highest-voted) cluster whose
// representative is within max_translation_mm (compared at the model's centroid, so that a
// rotation about a far-away object origin does not count as a translation) and
// max_rotation_deg; otherwise it starts a cluster. A cluster's score is its summed votes; its
// pose is the vote-weighted mean translation and the vote-weighted mean of its quaternions after
// aligning each one's sign with the representative's (q and -q are the same rotation; averaging
// them without aligning cancels them), renormalised.
#pragma once

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "binfuse/core/pose.h"

namespace binfuse::pose {

struct VotedPose {
  Pose T_scene_model = Pose::Identity();
  float votes = 0.0f;
};

struct PoseCluster {
  Pose T_scene_model = Pose::Identity();  // averaged
  double score = 0.0;                     // summed votes
  float best_votes = 0.0f;                // votes of the representative (the cluster's first pose)
  int size = 0;                           // poses merged
};

struct PoseClusteringConfig {
  double max_translation_mm = 5.0;  // the detector sets 0.1 d
  double max_rotation_deg = 12.0;
};

// Vote-weighted mean rotation of unit quaternions, each sign-aligned with the first; weights
// must be > 0. The result is normalised (identity for an empty input).
Eigen::Quaterniond average_rotation(std::span<const Eigen::Quaterniond> rotations,
                                    std::span<const double> weights);

// Rotation angle between two rotations, radians in [0, pi].
double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Clusters as described above, sorted by score (ties: earlier cluster first). Deterministic:
// poses with equal votes are taken in input order. `centre` is the model point at which
// translations are compared (the model centroid).
std::vector<PoseCluster> cluster_poses(std::span<const VotedPose> poses, const Eigen::Vector3d& centre,
                                       const PoseClusteringConfig& config);

}  // namespace binfuse::pose
