// The simulator with a real CAD model (T-LESS, ../shared/data/cad/tless): a pile of obj_02 in
// black plastic renders, and the part's size matches the model.
#include <gtest/gtest.h>

#include "binfuse/io/robi.h"
#include "binfuse/sim/generator.h"
#include "binfuse/sim/sim_writer.h"
#include "test_support.h"

namespace binfuse::sim {
namespace {

TEST(SimTless, PileOfATlessModelRendersAndReadsBack) {
  BINFUSE_REQUIRE_SHARED_DATA("cad/tless/obj_02.stl");
  const auto model = test::shared_data() / "cad/tless/obj_02.stl";
  const PartModel part = load_part_model(model, material_preset("black_plastic"));
  EXPECT_GT(part.diameter_mm, 30.0);  // T-LESS parts are 40-150 mm
  EXPECT_LT(part.diameter_mm, 160.0);
  test::TempDir tmp;
  SimulationConfig c;
  c.out_dir = tmp.path();
  c.model_file = model;
  c.material = "black_plastic";
  c.bin = "low";
  c.num_parts = 3;
  c.views = 2;
  c.scale = 0.25;
  const auto s = simulate(c);
  const io::RobiScene scene = io::read_robi_scene(s[0].scene_dir);
  EXPECT_EQ(scene.object_name, "obj_02");
  EXPECT_EQ(scene.objects.size(), 3u);
  const LabelImage mask = read_sim_mask(s[0].scene_dir, "view_0");
  EXPECT_GT(cv::countNonZero(mask > 0), 200);
}

}  // namespace
}  // namespace binfuse::sim
