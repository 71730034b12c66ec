// Open3D's exact point-to-mesh distance (t::geometry::RaycastingScene::ComputeDistance, Embree
// inside) as the peer of binfuse's eval::ClosestPointSurface in tests and benchmarks.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "binfuse/core/mesh.h"

namespace binfuse::peers {

// Unsigned distance (mm) of every point to the mesh's triangles.
std::vector<float> open3d_point_to_mesh_distance(const Mesh& mesh, const std::vector<Eigen::Vector3f>& points);

}  // namespace binfuse::peers
