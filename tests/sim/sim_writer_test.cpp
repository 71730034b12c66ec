#include "binfuse/sim/sim_writer.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/sim/mesh_builder.h"
#include "binfuse/sim/parts.h"
#include "test_support.h"

namespace binfuse::sim {
namespace {

TEST(SimWriter, StlReadsBackWithAnIndependentReader) {
  test::TempDir tmp;
  const PartModel gear = make_part("Gear");
  write_stl(tmp / "gear.stl", gear.mesh);
  const Mesh back = io::import_cad(tmp / "gear.stl");  // assimp
  EXPECT_EQ(back.num_triangles(), gear.mesh.num_triangles());
  EXPECT_NEAR(signed_volume(back), signed_volume(gear.mesh), 1e-3 * signed_volume(gear.mesh));
  EXPECT_TRUE(mesh_topology(back).closed());
}

TEST(SimWriter, MasksAndExactDepthRoundTrip) {
  test::TempDir tmp;
  LabelImage labels(4, 5, -1);
  labels(1, 1) = 0;
  labels(2, 3) = 7;
  DepthImage depth(4, 5, 0.0f);
  depth(2, 3) = 450.03125f;
  cv::Mat_<uint8_t> mats(4, 5, uint8_t{0});
  write_sim_view(tmp.path(), "view_0", depth, labels, mats, 0.03125);
  const LabelImage m = read_sim_mask(tmp.path(), "view_0");
  EXPECT_EQ(m(2, 3), 7);
  EXPECT_EQ(m(1, 1), 0);  // bin -> 0
  EXPECT_EQ(m(0, 0), 0);  // nothing -> 0
  EXPECT_FLOAT_EQ(read_sim_exact_depth(tmp.path(), "view_0", 0.03125)(2, 3), 450.03125f);
  EXPECT_THROW(read_sim_mask(tmp.path(), "view_9"), Error);
}

}  // namespace
}  // namespace binfuse::sim
