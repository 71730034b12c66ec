// Point cloud: points (mm), optional normals, and named per-point float attributes.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace binfuse {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // empty, or one per point (unit length)
  std::map<std::string, std::vector<float>> attributes;  // each one value per point

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
  // Throws binfuse::Error naming `where` when normals or attributes do not have one entry per point.
  void validate(const std::string& where) const;
};

}  // namespace binfuse
