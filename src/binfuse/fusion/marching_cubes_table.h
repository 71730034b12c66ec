// Marching-cubes case table, generated at start-up from first principles instead of being typed
// in: for each of the 256 inside/outside corner patterns, the zero crossings on the six cube faces
// are joined into oriented segments, the segments are chained into closed loops and each loop is
// fanned into triangles. A face with two diagonal inside corners always keeps the inside corners
// connected; the decision depends only on that face's four corners, so the two cubes sharing a
// face always agree and the surface has no cracks.
//
// Conventions: corner c sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1); a corner is "inside"
// when its SDF is negative (behind the surface). Edge e = 4 * axis + k joins corner
// edge_corner(e) and edge_corner(e) + (1 << axis). Triangles are ordered so that their normal
// (b - a) x (c - a) points from inside to outside, i.e. towards the camera.
#pragma once

#include <array>
#include <cstdint>

namespace binfuse::fusion {

struct CubeCase {
  uint8_t num_triangles = 0;
  std::array<std::array<uint8_t, 3>, 12> triangles{};  // cube edge ids
};

struct CubeEdge {
  uint8_t corner;  // lower corner
  uint8_t axis;    // 0 = x, 1 = y, 2 = z
};

const std::array<CubeCase, 256>& marching_cubes_table();
const std::array<CubeEdge, 12>& cube_edges();

}  // namespace binfuse::fusion
