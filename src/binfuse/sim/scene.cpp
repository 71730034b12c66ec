#include "binfuse/sim/scene.h"

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {

void BinConfig::validate() const {
  const bool ok = inner_length_mm > 0 && inner_width_mm > 0 && inner_height_mm > 0 && wall_mm > 0 && table_size_mm >= 0 &&
                  std::isfinite(inner_length_mm + inner_width_mm + inner_height_mm + wall_mm);
  require(ok, "bin dimensions must be positive", "bin", "use for example 280 x 190 x 90 mm, wall 4 mm");
}

Mesh make_bin_mesh(const BinConfig& b) {
  b.validate();
  const double L = b.inner_length_mm, W = b.inner_width_mm, H = b.inner_height_mm, t = b.wall_mm;
  PartBuilder builder;
  const auto slab = [&](double sx, double sy, double sz, double x, double y, double z) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(x, y, z);
    builder.add(transformed(make_box({sx, sy, sz}), pose), 0, false);
  };
  slab(L + 2 * t, W + 2 * t, t, 0, 0, -t / 2);                   // floor
  slab(t, W + 2 * t, H, (L + t) / 2, 0, H / 2);                  // +x wall
  slab(t, W + 2 * t, H, -(L + t) / 2, 0, H / 2);                 // -x wall
  slab(L, t, H, 0, (W + t) / 2, H / 2);                          // +y wall
  slab(L, t, H, 0, -(W + t) / 2, H / 2);                         // -y wall
  return builder.mesh;
}

Mesh make_table_mesh(const BinConfig& b) {
  if (b.table_size_mm <= 0.0) return {};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, -b.wall_mm - 5.0);
  return transformed(make_box({b.table_size_mm, b.table_size_mm, 10.0}), pose);
}

}  // namespace binfuse::sim
