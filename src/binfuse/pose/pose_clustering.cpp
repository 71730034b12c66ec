#include "binfuse/pose/pose_clustering.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_map>

namespace binfuse::pose {

Eigen::Quaterniond average_rotation(std::span<const Eigen::Quaterniond> rotations,
                                    std::span<const double> weights) {
  if (rotations.empty()) return Eigen::Quaterniond::Identity();
  const Eigen::Vector4d ref = rotations[0].coeffs();
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < rotations.size(); ++i) {
    const Eigen::Vector4d q = rotations[i].coeffs();
    sum += (q.dot(ref) < 0.0 ? -weights[i] : weights[i]) * q;
  }
  const double n = sum.norm();
  if (!(n > 0.0)) return rotations[0].normalized();
  Eigen::Quaterniond out;
  out.coeffs() = sum / n;
  return out;
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::AngleAxisd aa(a.transpose() * b);
  return std::abs(aa.angle());
}

std::vector<PoseCluster> cluster_poses(std::span<const VotedPose> poses, const Eigen::Vector3d& centre,
                                       const PoseClusteringConfig& config) {
  std::vector<uint32_t> order(poses.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return poses[a].votes > poses[b].votes; });
  // Representatives hashed by the cell (edge max_translation_mm) of their centre point; a match
  // lies in one of the 27 cells around a pose's own.
  const double cell = config.max_translation_mm;
  const double max_sq = config.max_translation_mm * config.max_translation_mm;
  // Same rotation within the angle <=> |q1 . q2| > cos(angle / 2).
  const double min_dot = std::cos(0.5 * config.max_rotation_deg * std::numbers::pi / 180.0);
  struct Member {
    Eigen::Vector3d centre;
    Eigen::Quaterniond q;
  };
  std::vector<Member> reps;
  std::vector<std::vector<uint32_t>> members;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x + (1 << 20)) << 42) | (static_cast<uint64_t>(y + (1 << 20)) << 21) |
           static_cast<uint64_t>(z + (1 << 20));
  };
  for (uint32_t idx : order) {
    const Pose& T = poses[idx].T_scene_model;
    const Eigen::Vector3d c = T * centre;
    const Eigen::Quaterniond q(T.linear());
    const auto cx = static_cast<int64_t>(std::floor(c.x() / cell));
    const auto cy = static_cast<int64_t>(std::floor(c.y() / cell));
    const auto cz = static_cast<int64_t>(std::floor(c.z() / cell));
    uint32_t best = UINT32_MAX;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (uint32_t k : it->second) {
            if (k >= best) break;  // lists are in creation order; an earlier match is kept
            if ((reps[k].centre - c).squaredNorm() < max_sq && std::abs(reps[k].q.dot(q)) > min_dot) {
              best = k;
              break;
            }
          }
        }
    if (best == UINT32_MAX) {
      best = static_cast<uint32_t>(reps.size());
      reps.push_back({c, q});
      members.emplace_back();
      grid[key(cx, cy, cz)].push_back(best);
    }
    members[best].push_back(idx);
  }
  std::vector<PoseCluster> clusters(reps.size());
  std::vector<Eigen::Quaterniond> qs;
  std::vector<double> ws;
  for (size_t k = 0; k < reps.size(); ++k) {
    qs.clear();
    ws.clear();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    double total = 0.0;
    for (uint32_t idx : members[k]) {
      const double w = poses[idx].votes;
      qs.emplace_back(poses[idx].T_scene_model.linear());
      ws.push_back(w);
      t += w * poses[idx].T_scene_model.translation();
      total += w;
    }
    PoseCluster& out = clusters[k];
    out.T_scene_model = Pose::Identity();
    out.T_scene_model.linear() = average_rotation(qs, ws).toRotationMatrix();
    out.T_scene_model.translation() =
        total > 0.0 ? Eigen::Vector3d(t / total) : poses[members[k][0]].T_scene_model.translation();
    out.score = total;
    out.best_votes = poses[members[k][0]].votes;
    out.size = static_cast<int>(members[k].size());
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const PoseCluster& a, const PoseCluster& b) { return a.score > b.score; });
  return clusters;
}

}  // namespace binfuse::pose
