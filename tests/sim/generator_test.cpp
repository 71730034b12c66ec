#include "binfuse/sim/generator.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/sim/mesh_builder.h"
#include "binfuse/sim/sim_writer.h"
#include "test_support.h"

namespace binfuse::sim {
namespace {

namespace fs = std::filesystem;

SimulationConfig small_config(const fs::path& out) {
  SimulationConfig c;
  c.out_dir = out;
  c.object = "DSub_connector";
  c.bin = "low";
  c.num_parts = 3;
  c.views = 3;
  c.scale = 0.25;
  c.seed = 42;
  return c;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Generator, RoundTripThroughTheRobiReaderWithConsistentExtras) {
  test::TempDir tmp;
  const auto summaries = simulate(small_config(tmp.path()));
  ASSERT_EQ(summaries.size(), 1u);
  const io::RobiScene scene = io::read_robi_scene(summaries[0].scene_dir);
  EXPECT_EQ(scene.object_name, "DSub_connector");
  ASSERT_EQ(scene.views.size(), 3u);
  EXPECT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.rig.left.width, 320);
  EXPECT_NEAR(scene.rig.left.fx, StereoRig::ensenso_default().scaled(0.25).left.fx, 1e-6);
  EXPECT_TRUE(fs::exists(scene.object_model_path()));
  const nlohmann::json scene_json = io::read_json_file(summaries[0].scene_dir / "Sim" / "scene.json");
  const nlohmann::json vis = io::read_json_file(summaries[0].scene_dir / "Sim" / "visibility.json");
  EXPECT_EQ(scene_json["top_centre_view"], "view_0");
  for (size_t i = 0; i < scene.views.size(); ++i) {
    const auto& view = scene.views[i];
    EXPECT_TRUE(view.has_pattern && view.has_stereo && view.has_gt_depth);
    // Recorded pose (no noise) equals the true pose in scene.json.
    const Pose truth = io::pose_from_json(scene_json["views"][i]["T_world_left_true"], "scene.json");
    EXPECT_TRUE(view.T_world_camera.isApprox(truth, 1e-12));
    const DepthImage raw = scene.load_depth(i);
    const DepthImage exact = read_sim_exact_depth(scene.scene_dir, view.name, scene.rig.depth_unit_mm);
    const LabelImage mask = read_sim_mask(scene.scene_dir, view.name);
    // Raw depth is mostly close to the exact depth on the matte bin floor (quarter scale: 1 px of
    // shift is about 8 mm at 480 mm, so compare generously).
    int close = 0, both = 0;
    for (int y = 0; y < raw.rows; ++y)
      for (int x = 0; x < raw.cols; ++x)
        if (raw(y, x) > 0 && exact(y, x) > 0 && mask(y, x) == 0) {
          ++both;
          close += std::abs(raw(y, x) - exact(y, x)) < 3.0f ? 1 : 0;
        }
    EXPECT_GT(close, 0.8 * both);
    for (int k = 1; k <= 3; ++k) {
      const auto& o = vis[view.name]["Object_" + std::to_string(k)];
      const double f = o["visib_fract"].get<double>();
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, 1.0);
      EXPECT_EQ(o["visible_px"].get<int64_t>(), cv::countNonZero(mask == k));
      EXPECT_GE(o["projected_px"].get<int64_t>(), o["visible_px"].get<int64_t>());
    }
  }
  const nlohmann::json realism = io::read_json_file(summaries[0].scene_dir / "Sim" / "realism.json");
  EXPECT_EQ(realism["views"], 3);
  EXPECT_TRUE(realism["by_class"].contains("high_gloss") || realism["by_class"].contains("matte"));
}

TEST(Generator, SameSeedSameBytes) {
  test::TempDir a, b;
  simulate(small_config(a.path()));
  simulate(small_config(b.path()));
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a.path())) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a.path());
    ASSERT_TRUE(fs::exists(b.path() / rel)) << rel;
    EXPECT_EQ(file_bytes(entry.path()), file_bytes(b.path() / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 30);
}

TEST(Generator, BadInputIsRefusedClearly) {
  test::TempDir tmp;
  SimulationConfig c = small_config(tmp.path());
  c.object = "Sprocket";
  EXPECT_THROW(simulate(c), Error);
  c = small_config(tmp.path());
  c.scale = 0.0;
  EXPECT_THROW(simulate(c), Error);
  c.scale = -0.5;
  EXPECT_THROW(simulate(c), Error);
  c = small_config(tmp.path());
  c.views = -1;
  EXPECT_THROW(simulate(c), Error);
  c = small_config(tmp.path());
  c.scenes = 0;
  EXPECT_THROW(simulate(c), Error);
  // F11: more parts than a bin holds, before any scene folder is made.
  c = small_config(tmp.path());
  c.num_parts = 100000;
  try {
    simulate(c);
    ADD_FAILURE() << "100000 parts were simulated";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "num_parts");
  }
  EXPECT_FALSE(fs::exists(tmp / "DSub_connector"));
  // Unreadable model.
  c = small_config(tmp.path());
  std::ofstream(tmp / "garbage.stl") << "this is not an STL file";
  c.model_file = tmp / "garbage.stl";
  EXPECT_THROW(simulate(c), Error);
  c.model_file = tmp / "missing.stl";
  EXPECT_THROW(simulate(c), Error);
  // An existing scene is refused unless overwrite.
  c = small_config(tmp.path());
  c.views = 1;
  simulate(c);
  EXPECT_THROW(simulate(c), Error);
  c.overwrite = true;
  EXPECT_NO_THROW(simulate(c));
}

TEST(Generator, NonManifoldModelWarnsButRenders) {
  test::TempDir tmp;
  Mesh open_box = make_box({40, 30, 20});
  open_box.triangles.pop_back();  // a hole: not closed
  write_stl(tmp / "open_box.stl", open_box);
  SimulationConfig c = small_config(tmp.path() / "out");
  c.model_file = tmp / "open_box.stl";
  c.material = "brass";
  c.views = 1;
  const auto s = simulate(c);
  ASSERT_EQ(s.size(), 1u);
  const nlohmann::json scene_json = io::read_json_file(s[0].scene_dir / "Sim" / "scene.json");
  EXPECT_FALSE(scene_json["part"]["closed_mesh"].get<bool>());
  const LabelImage mask = read_sim_mask(s[0].scene_dir, "view_0");
  EXPECT_GT(cv::countNonZero(mask > 0), 50);
}

}  // namespace
}  // namespace binfuse::sim
