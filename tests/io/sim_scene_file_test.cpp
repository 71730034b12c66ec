// read_sim_bin_inner_mm on hand-written Sim/scene.json files: nothing for real data (no file) or a
// file without the entry, the three numbers as written, and an Error naming the file and the entry
// for every malformed one.
#include "binfuse/io/sim_scene_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(SimSceneFile, BinInnerSizeAsWrittenOrNothing) {
  test::TempDir dir;
  EXPECT_EQ(sim_scene_file(dir.path()), dir.path() / "Sim" / "scene.json");
  EXPECT_FALSE(read_sim_bin_inner_mm(dir.path()).has_value());  // real data: no Sim/ folder
  std::filesystem::create_directories(dir.path() / "Sim");
  write_json_file(sim_scene_file(dir.path()), {{"bin", "full"}});
  EXPECT_FALSE(read_sim_bin_inner_mm(dir.path()).has_value());  // no entry
  write_json_file(sim_scene_file(dir.path()), {{"bin_inner_mm", {310.5, 210.25, 120.0}}});
  const auto inner = read_sim_bin_inner_mm(dir.path());
  ASSERT_TRUE(inner.has_value());
  EXPECT_EQ(*inner, Eigen::Vector3d(310.5, 210.25, 120.0));
}

TEST(SimSceneFile, MalformedBinInnerSizeIsAnErrorNamingTheFileAndEntry) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "Sim");
  const std::string file = sim_scene_file(dir.path()).string();
  const auto expect_error = [&](const std::string& says) {
    try {
      (void)read_sim_bin_inner_mm(dir.path());
      ADD_FAILURE() << "no error; expected one saying " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  };
  for (const nlohmann::json& bad : {nlohmann::json{1, 2}, nlohmann::json{1, 2, "3"}, nlohmann::json("big"),
                                    nlohmann::json{1, 2, 3, 4}}) {
    write_json_file(sim_scene_file(dir.path()), {{"bin_inner_mm", bad}});
    expect_error("'bin_inner_mm' must be 3 finite numbers");
  }
  for (const nlohmann::json& bad : {nlohmann::json{300, 0, 100}, nlohmann::json{300, 200, -1}}) {
    write_json_file(sim_scene_file(dir.path()), {{"bin_inner_mm", bad}});
    expect_error("'bin_inner_mm' must be 3 positive numbers");
  }
  std::ofstream(sim_scene_file(dir.path()), std::ios::trunc) << "{\"bin_inner_mm\": [1, 2";  // cut short
  expect_error("not valid JSON");
}

}  // namespace
}  // namespace binfuse::io
