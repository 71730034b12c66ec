// PLY files (Turk 1994 / the "PLY polygon file format"): read ASCII and binary little / big endian
// with any vertex properties and faces with any integer list count type; write binary little endian
// (or ASCII) with float x y z, optional nx ny nz and every named per-vertex attribute (for example
// "sigma" and "inlier_probability" of the PSDF surface, SPEC §8).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/core/point_cloud.h"

namespace binfuse::io {

// Vertices, faces (polygons triangulated as fans; faces with fewer than 3 vertices are skipped
// with a warning), normals when nx ny nz are all present, every other scalar vertex property
// -> vertex_attributes (as float). Other elements are skipped. Throws binfuse::Error naming the
// file for a missing file, a garbage or unsupported header, a truncated body or a bad index.
Mesh read_ply_mesh(const std::filesystem::path& path);
// The same, ignoring faces.
PointCloud read_ply_cloud(const std::filesystem::path& path);

using Rgb = std::array<uint8_t, 3>;

struct PlyWriteOptions {
  bool binary = true;  // binary little endian; false = ASCII (floats with round-trip precision)
  // When set (one entry per vertex): also "uchar red green blue" per vertex, which mesh viewers
  // (MeshLab, CloudCompare, Open3D) show directly (the paper's Fig. 10 colouring).
  const std::vector<Rgb>* vertex_colours = nullptr;
};

// Turbo colour map of values over [lo, hi] (saturating; non-finite values grey), for viewers.
std::vector<Rgb> turbo_colours(const std::vector<float>& values, float lo, float hi);
// Writes atomically. Faces as "list uchar int vertex_indices". Attribute names must be PLY
// identifiers (no whitespace) and must not clash with x y z nx ny nz; Error otherwise.
void write_ply(const std::filesystem::path& path, const Mesh& mesh, const PlyWriteOptions& = {});
void write_ply(const std::filesystem::path& path, const PointCloud& cloud,
               const PlyWriteOptions& = {});

}  // namespace binfuse::io
