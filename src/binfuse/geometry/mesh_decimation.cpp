#include "binfuse/geometry/mesh_decimation.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "binfuse/core/error.h"

namespace binfuse::geometry {

void DecimationConfig::validate() const {
  require(max_triangles >= 1, "max_triangles must be at least 1", "DecimationConfig.max_triangles",
          "ask for 1 or more triangles");
  require(std::isfinite(initial_cell_mm) && initial_cell_mm >= 0.0, "initial_cell_mm must be 0 (auto) or positive",
          "DecimationConfig.initial_cell_mm", "use 0 or a size in mm");
  require(std::isfinite(growth) && growth > 1.0, "growth must be above 1", "DecimationConfig.growth", "use e.g. 1.25");
}

namespace {

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellKeyHash {
  size_t operator()(const CellKey& k) const {
    return static_cast<size_t>((static_cast<uint64_t>(k.x) * 73856093ULL) ^ (static_cast<uint64_t>(k.y) * 19349663ULL) ^
                               (static_cast<uint64_t>(k.z) * 83492791ULL));
  }
};

Mesh cluster(const Mesh& in, double cell_mm) {
  const Eigen::Vector3f origin = [&] {
    Eigen::Vector3f lo = in.vertices.front();
    for (const auto& v : in.vertices) lo = lo.cwiseMin(v);
    return lo;
  }();
  std::unordered_map<CellKey, uint32_t, CellKeyHash> cells;
  std::vector<uint32_t> cell_of(in.vertices.size());
  std::vector<uint32_t> count;
  for (size_t i = 0; i < in.vertices.size(); ++i) {
    const Eigen::Vector3d p = (in.vertices[i] - origin).cast<double>() / cell_mm;
    const CellKey k{static_cast<int64_t>(std::floor(p.x())), static_cast<int64_t>(std::floor(p.y())),
                    static_cast<int64_t>(std::floor(p.z()))};
    const auto [it, inserted] = cells.try_emplace(k, static_cast<uint32_t>(count.size()));
    if (inserted) count.push_back(0);
    cell_of[i] = it->second;
    ++count[it->second];
  }
  // Only vertices that some triangle uses (or all, for a point set) define the output vertices.
  Mesh out;
  const size_t n = count.size();
  std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> nsum(in.normals.empty() ? 0 : n, Eigen::Vector3d::Zero());
  std::map<std::string, std::vector<double>> asum;
  for (const auto& [name, values] : in.vertex_attributes) asum[name].assign(n, 0.0);
  std::map<std::string, std::vector<uint32_t>> afinite;
  for (const auto& [name, values] : in.vertex_attributes) afinite[name].assign(n, 0);
  for (size_t i = 0; i < in.vertices.size(); ++i) {
    const uint32_t c = cell_of[i];
    sum[c] += in.vertices[i].cast<double>();
    if (!nsum.empty()) nsum[c] += in.normals[i].cast<double>();
    for (const auto& [name, values] : in.vertex_attributes) {
      if (!std::isfinite(values[i])) continue;
      asum[name][c] += values[i];
      ++afinite[name][c];
    }
  }
  out.vertices.resize(n);
  for (size_t c = 0; c < n; ++c) out.vertices[c] = (sum[c] / count[c]).cast<float>();
  if (!nsum.empty()) {
    out.normals.resize(n);
    for (size_t c = 0; c < n; ++c) {
      const double len = nsum[c].norm();
      out.normals[c] = len > 0.0 ? (nsum[c] / len).cast<float>() : Eigen::Vector3f(0, 0, 1);
    }
  }
  for (const auto& [name, values] : asum) {
    auto& o = out.vertex_attributes[name];
    o.resize(n);
    const auto& k = afinite[name];
    for (size_t c = 0; c < n; ++c)
      o[c] = k[c] > 0 ? static_cast<float>(values[c] / k[c]) : std::numeric_limits<float>::quiet_NaN();
  }
  struct TriHash {
    size_t operator()(const Triangle& t) const {
      return (static_cast<size_t>(t[0]) * 2654435761ULL) ^ (static_cast<size_t>(t[1]) * 40503ULL) ^ t[2];
    }
  };
  std::unordered_set<Triangle, TriHash> seen;
  for (const Triangle& t : in.triangles) {
    Triangle m{cell_of[t[0]], cell_of[t[1]], cell_of[t[2]]};
    if (m[0] == m[1] || m[1] == m[2] || m[0] == m[2]) continue;
    // The same triangle with either winding counts once: key by the sorted indices.
    Triangle key = m;
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) continue;
    out.triangles.push_back(m);
  }
  return out;
}

}  // namespace

DecimationResult decimate_mesh(const Mesh& mesh, const DecimationConfig& config) {
  config.validate();
  mesh.validate("decimate_mesh input");
  DecimationResult r;
  r.input_triangles = mesh.triangles.size();
  // A point set (no triangles) is thinned to max_triangles points by the same clustering.
  const size_t size = mesh.triangles.empty() ? mesh.vertices.size() : mesh.triangles.size();
  if (size <= config.max_triangles) {
    r.mesh = mesh;
    return r;
  }
  double cell = config.initial_cell_mm;
  if (cell <= 0.0) {
    double area = mesh.surface_area();
    if (mesh.triangles.empty() || !(area > 0.0)) {
      Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
      for (const auto& v : mesh.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const double e = std::max(1e-6, static_cast<double>((hi - lo).norm()));
      area = e * e;
    }
    cell = std::sqrt(2.0 * area / static_cast<double>(config.max_triangles));
  }
  for (int attempt = 0; attempt < 200; ++attempt, cell *= config.growth) {
    Mesh m = cluster(mesh, cell);
    const size_t got = mesh.triangles.empty() ? m.vertices.size() : m.triangles.size();
    if (got <= config.max_triangles) {
      r.mesh = std::move(m);
      r.cell_mm = cell;
      return r;
    }
  }
  throw Error("the mesh could not be decimated to " + std::to_string(config.max_triangles) + " triangles",
              "DecimationConfig.max_triangles", "ask for more triangles");
}

}  // namespace binfuse::geometry
