#include "binfuse/fusion/incidence.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"

namespace binfuse::fusion {

std::string to_string(SdfDistance d) {
  switch (d) {
    case SdfDistance::incidence: return "incidence";
    case SdfDistance::incidence_projective_band: return "incidence-projective-band";
    case SdfDistance::projective: break;
  }
  return "projective";
}

SdfDistance sdf_distance_from_string(const std::string& name, const std::string& where) {
  for (const SdfDistance d : {SdfDistance::projective, SdfDistance::incidence, SdfDistance::incidence_projective_band})
    if (name == to_string(d)) return d;
  throw Error("unknown signed-distance kind '" + name + "'", where,
              "use projective (SPEC §6), incidence or incidence-projective-band");
}

void validate_max_incidence(double max_incidence_deg) {
  require(std::isfinite(max_incidence_deg) && max_incidence_deg >= 0.0 && max_incidence_deg < 90.0,
          "the largest incidence angle must be in [0, 90) degrees", "max_incidence_deg",
          "use e.g. 75 (cos 75 deg = 0.26: F shrinks at most 4x)");
}

FloatImage incidence_cosine(const DepthImage& depth_mm, const Camera& camera, double max_incidence_deg) {
  validate_max_incidence(max_incidence_deg);
  const int w = depth_mm.cols, h = depth_mm.rows;
  const auto floor_cos = static_cast<float>(std::cos(max_incidence_deg * std::numbers::pi / 180.0));
  FloatImage out(h, w, 1.0f);
  const auto fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const auto cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  auto point = [&](int u, int v, float z) {
    return Eigen::Vector3f((static_cast<float>(u) - cx) / fx * z, (static_cast<float>(v) - cy) / fy * z, z);
  };
  auto valid = [](float z) { return z > 0.0f && std::isfinite(z); };
  tbb::parallel_for(0, h, [&](int v) {
    const float* row = depth_mm.ptr<float>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const float z = row[u];
      if (!valid(z)) continue;
      const Eigen::Vector3f p = point(u, v, z);
      // Tangent along u and v: central difference where both neighbours have depth, else one-sided.
      auto tangent = [&](int du, int dv) -> Eigen::Vector3f {
        const int u0 = u - du, v0 = v - dv, u1 = u + du, v1 = v + dv;
        const bool has0 = u0 >= 0 && v0 >= 0 && valid(depth_mm(v0, u0));
        const bool has1 = u1 < w && v1 < h && valid(depth_mm(v1, u1));
        const Eigen::Vector3f a = has0 ? point(u0, v0, depth_mm(v0, u0)) : p;
        const Eigen::Vector3f b = has1 ? point(u1, v1, depth_mm(v1, u1)) : p;
        return b - a;
      };
      const Eigen::Vector3f n = tangent(1, 0).cross(tangent(0, 1));
      const float nn = n.norm();
      if (!(nn > 0.0f)) continue;
      const float c = std::abs(n.dot(p)) / (nn * p.norm());
      o[u] = std::max(c, floor_cos);
    }
  });
  return out;
}

}  // namespace binfuse::fusion
