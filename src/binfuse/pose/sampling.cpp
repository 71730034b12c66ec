#include "binfuse/pose/sampling.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"

namespace binfuse::pose {

double point_set_diameter(std::span<const Eigen::Vector3f> points) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p.cast<double>();
  c /= static_cast<double>(points.size());
  std::vector<std::pair<double, uint32_t>> by_radius(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    by_radius[i] = {(points[i].cast<double>() - c).norm(), static_cast<uint32_t>(i)};
  std::sort(by_radius.begin(), by_radius.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  // |p_i - p_j| <= r_i + r_j: once r_i + r_max cannot beat the best, no later pair can.
  double best_sq = 0.0;
  const double r_max = by_radius.front().first;
  for (size_t a = 0; a < by_radius.size(); ++a) {
    const double ra = by_radius[a].first;
    if ((ra + r_max) * (ra + r_max) <= best_sq) break;
    const Eigen::Vector3d pa = points[by_radius[a].second].cast<double>();
    for (size_t b = a + 1; b < by_radius.size(); ++b) {
      const double rb = by_radius[b].first;
      if ((ra + rb) * (ra + rb) <= best_sq) break;
      best_sq = std::max(best_sq, (pa - points[by_radius[b].second].cast<double>()).squaredNorm());
    }
  }
  return std::sqrt(best_sq);
}

PointCloud sample_mesh_surface(const Mesh& mesh, double spacing_mm) {
  require(!mesh.triangles.empty(), "the mesh has no triangles to sample", "model mesh",
          "pass a triangle mesh (STL, OBJ, PLY with faces) or a point cloud with normals");
  require(std::isfinite(spacing_mm) && spacing_mm > 0.0, "the surface sample spacing must be positive",
          "sample spacing", "use 0.05 x the model diameter or less");
  PointCloud out;
  const double per_area = 1.0 / (spacing_mm * spacing_mm);
  double carry = 0.0;
  uint64_t counter = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0.0)) continue;
    const Eigen::Vector3f n = cross.normalized().cast<float>();
    carry += area * per_area;
    const auto count = static_cast<long>(std::floor(carry));
    carry -= static_cast<double>(count);
    for (long s = 0; s < count; ++s) {
      const uint64_t h = splitmix64(++counter);
      double u = static_cast<double>(h >> 40) / static_cast<double>(1ull << 24);
      double v = static_cast<double>((h >> 16) & 0xFFFFFFull) / static_cast<double>(1ull << 24);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      out.points.push_back((a + u * (b - a) + v * (c - a)).cast<float>());
      out.normals.push_back(n);
    }
  }
  return out;
}

void VoxelSubsampleConfig::validate(const std::string& where) const {
  require(std::isfinite(voxel_mm) && voxel_mm > 0.0, "the voxel size must be positive",
          where + ".voxel_mm", "use 0.05 x the model diameter");
  require(std::isfinite(normal_cluster_deg) && normal_cluster_deg > 0.0 && normal_cluster_deg <= 180.0,
          "the normal cluster angle must be in (0, 180] degrees", where + ".normal_cluster_deg",
          "use 30");
  require(std::isfinite(min_cluster_fraction) && min_cluster_fraction >= 0.0 && min_cluster_fraction <= 1.0,
          "the minimum normal cluster fraction must be in [0, 1]", where + ".min_cluster_fraction",
          "use 0 (keep every cluster) or 0.2");
}

PointCloud voxel_subsample(const PointCloud& cloud, const VoxelSubsampleConfig& config) {
  config.validate("voxel subsampling");
  PointCloud out;
  if (cloud.empty()) return out;
  const bool normals = cloud.has_normals();
  const double inv = 1.0 / config.voxel_mm;
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    // 21 bits per axis (offset so that negative coordinates stay positive): +-1e6 voxels.
    auto cell = [&](float x) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1FFFFFull;
    };
    keyed.emplace_back((cell(p.x()) << 42) | (cell(p.y()) << 21) | cell(p.z()), static_cast<uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  const float cos_limit = static_cast<float>(std::cos(config.normal_cluster_deg * std::numbers::pi / 180.0));
  struct Cluster {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3f normal_sum = Eigen::Vector3f::Zero();
    Eigen::Vector3f first_normal = Eigen::Vector3f::Zero();
    int count = 0;
  };
  std::vector<Cluster> clusters;
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin;
    while (end < keyed.size() && keyed[end].first == keyed[begin].first) ++end;
    clusters.clear();
    for (size_t k = begin; k < end; ++k) {
      const uint32_t i = keyed[k].second;
      Cluster* target = nullptr;
      if (normals) {
        for (Cluster& c : clusters)
          if (c.first_normal.dot(cloud.normals[i]) >= cos_limit) {
            target = &c;
            break;
          }
      } else if (!clusters.empty()) {
        target = &clusters.front();
      }
      if (target == nullptr) {
        clusters.emplace_back();
        target = &clusters.back();
        if (normals) target->first_normal = cloud.normals[i];
      }
      target->sum += cloud.points[i].cast<double>();
      if (normals) target->normal_sum += cloud.normals[i];
      ++target->count;
    }
    if (normals && config.min_cluster_fraction > 0.0 && clusters.size() > 1) {
      // Small clusters are scatter of the normals, not a second surface: they join the kept
      // cluster whose mean normal is nearest (ties: the first).
      const auto total = static_cast<double>(end - begin);
      const auto min_count = config.min_cluster_fraction * total;
      size_t largest = 0;
      for (size_t k = 1; k < clusters.size(); ++k)
        if (clusters[k].count > clusters[largest].count) largest = k;
      std::vector<char> keep(clusters.size(), 0);
      for (size_t k = 0; k < clusters.size(); ++k) keep[k] = k == largest || clusters[k].count >= min_count;
      for (size_t k = 0; k < clusters.size(); ++k) {
        if (keep[k]) continue;
        size_t target = largest;
        float best = -2.0f;
        for (size_t j = 0; j < clusters.size(); ++j) {
          if (!keep[j]) continue;
          const float dot = clusters[j].normal_sum.normalized().dot(clusters[k].normal_sum.normalized());
          if (dot > best) best = dot, target = j;
        }
        clusters[target].sum += clusters[k].sum;
        clusters[target].normal_sum += clusters[k].normal_sum;
        clusters[target].count += clusters[k].count;
        clusters[k].count = 0;
      }
    }
    for (const Cluster& c : clusters) {
      if (c.count == 0) continue;
      out.points.push_back((c.sum / c.count).cast<float>());
      if (normals) {
        const float len = c.normal_sum.norm();
        out.normals.push_back(len > 0.0f ? Eigen::Vector3f(c.normal_sum / len) : c.first_normal);
      }
    }
    begin = end;
  }
  return out;
}

}  // namespace binfuse::pose
