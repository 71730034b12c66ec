#include "binfuse/fusion/marching_cubes_table.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace binfuse::fusion {
namespace {

Eigen::Vector3d corner_position(int c) { return {double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)}; }

std::array<CubeEdge, 12> make_edges() {
  std::array<CubeEdge, 12> edges{};
  for (int axis = 0; axis < 3; ++axis) {
    int k = 0;
    for (int c = 0; c < 8; ++c)
      if (((c >> axis) & 1) == 0)
        edges[static_cast<size_t>(4 * axis + k++)] = {static_cast<uint8_t>(c), static_cast<uint8_t>(axis)};
  }
  return edges;
}

int edge_between(const std::array<CubeEdge, 12>& edges, int c0, int c1) {
  const int lower = c0 < c1 ? c0 : c1;
  const int diff = c0 ^ c1;
  const int axis = diff == 1 ? 0 : diff == 2 ? 1 : 2;
  for (int e = 0; e < 12; ++e)
    if (edges[static_cast<size_t>(e)].corner == lower && edges[static_cast<size_t>(e)].axis == axis) return e;
  return -1;
}

std::array<CubeCase, 256> make_table() {
  const auto edges = make_edges();
  // The six faces, corners counter-clockwise seen from outside the cube. For the face normal to
  // axis a on side s, axes (b, c, a) with b = a+1, c = a+2 are right-handed, so (0,0) (1,0) (1,1)
  // (0,1) in (b, c) is counter-clockwise seen from +a; the s = 0 face (seen from -a) is reversed.
  std::array<std::array<int, 4>, 6> faces{};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int s = 0; s < 2; ++s) {
      auto corner = [&](int ib, int ic) { return (s << a) | (ib << b) | (ic << c); };
      std::array<int, 4> f = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
      if (s == 0) f = {corner(0, 0), corner(0, 1), corner(1, 1), corner(1, 0)};
      faces[static_cast<size_t>(2 * a + s)] = f;
    }
  }

  std::array<CubeCase, 256> table{};
  std::vector<std::vector<int>> loops_of_case[256];
  for (int mask = 0; mask < 256; ++mask) {
    auto inside = [mask](int corner) { return ((mask >> corner) & 1) != 0; };
    std::array<int, 12> next{};
    next.fill(-1);
    for (const auto& f : faces) {
      // Crossings in counter-clockwise order: exits (inside -> outside) and enters.
      std::vector<std::pair<int, bool>> crossings;  // (edge, is_exit)
      for (int i = 0; i < 4; ++i) {
        const int q0 = f[static_cast<size_t>(i)], q1 = f[static_cast<size_t>((i + 1) % 4)];
        if (inside(q0) != inside(q1)) crossings.emplace_back(edge_between(edges, q0, q1), inside(q0));
      }
      // Each exit joins the next enter counter-clockwise: the segment cuts off an outside arc, so
      // on a face with two diagonal inside corners the inside corners stay connected.
      const size_t n = crossings.size();
      for (size_t i = 0; i < n; ++i) {
        if (!crossings[i].second) continue;
        for (size_t j = 1; j < n; ++j) {
          const auto& candidate = crossings[(i + j) % n];
          if (!candidate.second) {
            next[static_cast<size_t>(crossings[i].first)] = candidate.first;
            break;
          }
        }
      }
    }
    std::array<bool, 12> visited{};
    for (int start = 0; start < 12; ++start) {
      if (next[static_cast<size_t>(start)] < 0 || visited[static_cast<size_t>(start)]) continue;
      std::vector<int> loop;
      for (int e = start; !visited[static_cast<size_t>(e)]; e = next[static_cast<size_t>(e)]) {
        visited[static_cast<size_t>(e)] = true;
        loop.push_back(e);
      }
      loops_of_case[mask].push_back(loop);
    }
  }

  // Orientation: find out once whether the fan of a loop points outwards (case "corner 0 inside":
  // the outward normal has a positive component along (1, 1, 1)), and order all fans to match.
  auto edge_midpoint = [&](int e) {
    const auto& ce = edges[static_cast<size_t>(e)];
    return Eigen::Vector3d(corner_position(ce.corner) + 0.5 * Eigen::Vector3d::Unit(ce.axis));
  };
  const auto& probe = loops_of_case[1].front();
  const Eigen::Vector3d n = (edge_midpoint(probe[1]) - edge_midpoint(probe[0]))
                                .cross(edge_midpoint(probe[2]) - edge_midpoint(probe[0]));
  const bool reverse = n.dot(Eigen::Vector3d::Ones()) < 0.0;

  for (int mask = 0; mask < 256; ++mask) {
    CubeCase& cc = table[static_cast<size_t>(mask)];
    for (const auto& loop : loops_of_case[mask]) {
      for (size_t i = 1; i + 1 < loop.size(); ++i) {
        std::array<uint8_t, 3> tri = {static_cast<uint8_t>(loop[0]), static_cast<uint8_t>(loop[i]),
                                      static_cast<uint8_t>(loop[i + 1])};
        if (reverse) std::swap(tri[1], tri[2]);
        cc.triangles[cc.num_triangles++] = tri;
      }
    }
  }
  return table;
}

}  // namespace

const std::array<CubeEdge, 12>& cube_edges() {
  static const std::array<CubeEdge, 12> edges = make_edges();
  return edges;
}

const std::array<CubeCase, 256>& marching_cubes_table() {
  static const std::array<CubeCase, 256> table = make_table();
  return table;
}

}  // namespace binfuse::fusion
