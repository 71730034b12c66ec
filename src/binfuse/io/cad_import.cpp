#include "binfuse/io/cad_import.h"

#include <spdlog/spdlog.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace fs = std::filesystem;

namespace {

// Key of a vertex position by its exact bits (welding is exact: STL writes each shared corner with
// the same float bits; near-coincident but different vertices are left alone).
struct PositionKey {
  uint32_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.x;
    h = h * 0x9E3779B97F4A7C15ull ^ k.y;
    h = h * 0x9E3779B97F4A7C15ull ^ k.z;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};
PositionKey key_of(const Eigen::Vector3f& p) {
  // +0.0f: -0 and +0 weld together.
  return {std::bit_cast<uint32_t>(p.x() + 0.0f), std::bit_cast<uint32_t>(p.y() + 0.0f),
          std::bit_cast<uint32_t>(p.z() + 0.0f)};
}

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, double scale,
             Mesh& mesh, std::unordered_map<PositionKey, uint32_t, PositionKeyHash>& index_of,
             size_t& degenerate) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[node->mMeshes[m]];
    std::vector<uint32_t> local(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D p = transform * am->mVertices[v];
      const Eigen::Vector3f q(static_cast<float>(p.x * scale), static_cast<float>(p.y * scale),
                              static_cast<float>(p.z * scale));
      const auto [it, inserted] = index_of.try_emplace(key_of(q), static_cast<uint32_t>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back(q);
      local[v] = it->second;
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      const Triangle t{local[face.mIndices[0]], local[face.mIndices[1]], local[face.mIndices[2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        ++degenerate;
        continue;
      }
      mesh.triangles.push_back(t);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collect(scene, node->mChildren[c], transform, scale, mesh, index_of, degenerate);
}

}  // namespace

Mesh import_cad(const fs::path& path, const CadImportOptions& options) {
  const std::string where = path.string();
  require(fs::is_regular_file(path), "CAD model does not exist", where, "check the path");
  require(std::isfinite(options.scale_to_mm) && options.scale_to_mm > 0.0,
          "scale_to_mm must be positive", where, "use 1 for mm, 1000 for metres");
  Assimp::Importer importer;
  // Triangulate only: points and lines are skipped below. (aiProcess_SortByPType would do that
  // too, but with Triangulate on a points-only file assimp 5.2 leaks the removed meshes.)
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate);
  require(scene != nullptr && scene->mRootNode != nullptr,
          std::string("cannot read the CAD model: ") + importer.GetErrorString(), where,
          "give an STL, OBJ, PLY, OFF or another format assimp reads");
  Mesh mesh;
  std::unordered_map<PositionKey, uint32_t, PositionKeyHash> index_of;
  size_t degenerate = 0;
  collect(scene, scene->mRootNode, aiMatrix4x4(), options.scale_to_mm, mesh, index_of, degenerate);
  require(!mesh.triangles.empty(), "CAD model has no triangles", where,
          "give a surface mesh (points and lines are ignored)");
  // Vertices only used by dropped triangles are harmless but are removed for a clean mesh.
  std::vector<uint32_t> remap(mesh.vertices.size(), UINT32_MAX);
  std::vector<Eigen::Vector3f> used;
  used.reserve(mesh.vertices.size());
  for (Triangle& t : mesh.triangles)
    for (uint32_t& i : t) {
      if (remap[i] == UINT32_MAX) {
        remap[i] = static_cast<uint32_t>(used.size());
        used.push_back(mesh.vertices[i]);
      }
      i = remap[i];
    }
  mesh.vertices = std::move(used);
  mesh.validate(where);
  mesh.compute_vertex_normals();
  if (degenerate > 0) spdlog::debug("{}: {} degenerate triangles removed", where, degenerate);
  Eigen::Vector3f lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  if ((hi - lo).norm() < 1.0f)
    spdlog::warn("{}: model is smaller than 1 mm across; is it in metres? (scale_to_mm = 1000)", where);
  return mesh;
}

EdgeTopology edge_topology(const Mesh& mesh) {
  std::unordered_map<uint64_t, uint32_t> uses;
  uses.reserve(mesh.triangles.size() * 2);
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      ++uses[key];
    }
  EdgeTopology topology;
  topology.edges = uses.size();
  for (const auto& [key, n] : uses) {
    if (n == 1) ++topology.boundary_edges;
    else if (n > 2) ++topology.non_manifold_edges;
  }
  return topology;
}

}  // namespace binfuse::io
