// Integration (issue 16 item 4): two bench-recon processes started at once on one work folder (the
// same run started twice by mistake) share the scenes through per-scene claims (io::TaskClaim)
// instead of writing the same scene at the same time: every scene is simulated once and evaluated
// once over both processes, both finish, and the merged results hold every test scene.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(CliSharedWorkFolder, TwoIdenticalRunsAtOnceShareTheScenesAndCorruptNothing) {
  test::TempDir dir;
  const std::string work = (dir.path() / "work").string(), out = (dir.path() / "docs").string();
  const std::string args = "bench-recon --work " + work + " --out " + out +
                           " --preset quick --parts Gear --full-bins 3 --low-bins 0 --scene-views 3 --no-sweep"
                           " --voxel-mm 1.5 --truncation-mm 4.5 --convergence-every 0 --commit test";
  test::CliResult a, b;
  std::thread first([&] { a = test::run_binfuse(args); });
  std::thread second([&] { b = test::run_binfuse(args); });
  first.join();
  second.join();
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_EQ(b.status, 0) << b.output;
  const std::string both = a.output + b.output;
  for (int n = 1; n <= 3; ++n) {
    const std::string id = "Gear_Scene_" + std::to_string(n);
    EXPECT_EQ(count_of(both, "simulated " + id + " "), 1u) << both;
    const auto scene = io::read_robi_scene(dir.path() / "work" / "data" / "Gear" / ("Scene_" + std::to_string(n)));
    EXPECT_EQ(scene.views.size(), 3u) << id;
  }
  EXPECT_EQ(count_of(both, "swept Gear_Scene_1 "), 1u) << both;
  EXPECT_EQ(count_of(both, "training the inlier model"), 1u) << both;
  // Scenes 2 and 3 are the test split: each evaluated (its per-scene table printed) once.
  for (const std::string scene : {"Scene_2", "Scene_3"}) {
    const std::string id = "Gear_" + scene;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "work" / "results" / (id + ".json"))) << id;
    const nlohmann::json r = io::read_json_file(dir.path() / "work" / "results" / (id + ".json"));
    EXPECT_TRUE(r.contains("seconds")) << id;
    EXPECT_EQ(count_of(both, "Gear/" + scene + " (full bin"), 1u) << both;
  }
  const nlohmann::json j = io::read_json_file(dir.path() / "docs" / "results.json");
  EXPECT_EQ(j["table1"]["total"]["all"]["psdf"]["scenes"], 2) << j.dump(1);
  // No claim is left behind by a process that finished.
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "work" / "claims"))
    ADD_FAILURE() << "left behind: " << e.path();
}

}  // namespace
}  // namespace binfuse
