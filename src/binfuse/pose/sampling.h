// Point sampling shared by the PPF model and the scene preprocessing (SPEC §10.1): the diameter
// of a point set, uniform samples of a mesh surface, and voxel subsampling that keeps differently
// oriented surfaces apart (the two faces of a thin sheet fall into one voxel but must stay two
// oriented points).
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/core/point_cloud.h"

namespace binfuse::pose {

// Largest distance between two points (exact; pairs that cannot beat the best so far are pruned
// by their distances to the centroid). 0 for fewer than 2 points. mm.
double point_set_diameter(std::span<const Eigen::Vector3f> points);

// Area-uniform samples of the mesh surface at about `spacing_mm` (one sample per spacing^2 of
// area, fractions carried from triangle to triangle so that small triangles are not lost), each
// with its triangle's normal (the winding gives the outside). Deterministic (hashed barycentric
// coordinates). Throws binfuse::Error for a mesh without triangles or a spacing <= 0.
PointCloud sample_mesh_surface(const Mesh& mesh, double spacing_mm);

struct VoxelSubsampleConfig {
  double voxel_mm = 1.0;  // edge of the cubic voxels
  // Points of one voxel whose normals differ by more than this (degrees) become separate output
  // points; only used when the cloud has normals.
  double normal_cluster_deg = 30.0;
  // A normal cluster with fewer than this fraction of its voxel's points joins the kept cluster
  // with the nearest mean normal (the largest cluster is always kept): on a fused mesh the vertex
  // normals scatter by tens of degrees, and without this a voxel of one surface splits into
  // several points (docs/pose.md, "Fused meshes"). 0 = every cluster stays, in [0, 1].
  double min_cluster_fraction = 0.0;
  void validate(const std::string& where) const;
};

// One point per voxel (per normal cluster of a voxel when the cloud has normals): the mean point
// and the renormalised mean normal. Output order: by voxel key, then by first member, so the
// result does not depend on anything but the input order.
PointCloud voxel_subsample(const PointCloud& cloud, const VoxelSubsampleConfig& config);

}  // namespace binfuse::pose
