// load_material_map on a hand-written Sim/ folder: the ids as written and the names of
// scene.json in order; nothing for a scene without one; an error for a map of the wrong type.
#include "binfuse/io/material_map.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(MaterialMap, IdsAndNamesOfTheSimulatorsFiles) {
  test::TempDir dir;
  RobiScene scene;
  scene.scene_dir = dir.path();
  scene.views.resize(1);
  scene.views[0].name = "v0";
  EXPECT_TRUE(load_material_map(scene, 0).ids.empty());  // real data: no Sim/ folder
  std::filesystem::create_directories(dir.path() / "Sim" / "Material");
  cv::Mat_<uint8_t> ids(2, 2, uint8_t{0});
  ids(0, 1) = 1;
  ids(1, 1) = 2;
  ASSERT_TRUE(cv::imwrite((dir.path() / "Sim" / "Material" / "MATERIAL_v0.png").string(), ids));
  std::ofstream(dir.path() / "Sim" / "scene.json")
      << R"({"materials": [{"name": "high_gloss"}, {"name": "matte"}]})";
  const MaterialMap m = load_material_map(scene, 0);
  EXPECT_EQ(m.names, (std::vector<std::string>{"high_gloss", "matte"}));
  ASSERT_EQ(m.ids.rows, 2);
  EXPECT_EQ(m.ids(0, 0), 0);
  EXPECT_EQ(m.ids(0, 1), 1);
  EXPECT_EQ(m.ids(1, 1), 2);
  const cv::Mat_<uint16_t> wide(2, 2, uint16_t{1});
  ASSERT_TRUE(cv::imwrite((dir.path() / "Sim" / "Material" / "MATERIAL_v0.png").string(), wide));
  EXPECT_THROW(load_material_map(scene, 0), Error);
}

}  // namespace
}  // namespace binfuse::io
