// Integration: the binfuse program end to end (analytic-scene -> info -> fuse), and its answers to
// bad input: a clear "error: ..." naming the file or parameter, exit status 2, no crash, and an
// existing output file left untouched.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>
#include <vector>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/io/ply.h"

#include <algorithm>
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using Result = test::CliResult;
inline Result run(const std::string& args) { return test::run_binfuse(args); }

class CliFuse : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const Result r = run("analytic-scene --out " + (dir_->path() / "data").string() +
                         " --views 4 --scale 0.25 --outlier-fraction 0.02");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string scene() { return (dir_->path() / "data/Analytic/Scene_1").string(); }
  static test::TempDir* dir_;
};
test::TempDir* CliFuse::dir_ = nullptr;

TEST_F(CliFuse, InfoDescribesTheScene) {
  const Result r = run("info " + scene());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("views         4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("320x256"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Object_6"), std::string::npos) << r.output;
}

TEST_F(CliFuse, TsdfAndWthrWriteMeshesOnTheTrueSurface) {
  const auto out = dir_->path() / "tsdf.ply";
  const Result r = run("fuse " + scene() + " --method tsdf --voxel-mm 1 --truncation-mm 3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf: 4 views"), std::string::npos) << r.output;
  const Mesh tsdf = io::read_ply_mesh(out);
  ASSERT_GT(tsdf.num_triangles(), 1000u);
  // Against the exact analytic bin: the median vertex lies within a third of a voxel.
  const AnalyticScene truth = AnalyticScene::demo_bin();
  std::vector<double> d;
  for (const auto& v : tsdf.vertices) d.push_back(std::abs(truth.signed_distance(v.cast<double>())));
  std::nth_element(d.begin(), d.begin() + static_cast<ptrdiff_t>(d.size() / 2), d.end());
  EXPECT_LT(d[d.size() / 2], 0.33);

  const auto out_w = dir_->path() / "wthr.ply";
  const Result rw = run("fuse " + scene() + " --method tsdf-wthr --voxel-mm 1 --truncation-mm 3 --out " + out_w.string());
  ASSERT_EQ(rw.status, 0) << rw.output;
  const Mesh wthr = io::read_ply_mesh(out_w);
  // W_thr = 3 of 4 views keeps less surface than plain TSDF.
  EXPECT_LT(wthr.num_vertices(), tsdf.num_vertices());
  EXPECT_GT(wthr.num_vertices(), 0u);
}

// F11 (docs/reliability.md): the PSDF's --inlier-model and --observation-cache given to a TSDF
// method are not read (a missing model is no error, no cache folder is made), with a warning each.
TEST_F(CliFuse, PsdfOnlyInputsWithATsdfMethodWarnThatTheyAreIgnored) {
  const auto out = dir_->path() / "ignored.ply";
  const std::string model = (dir_->path() / "no_model.json").string();
  const auto cache = dir_->path() / "no_cache";
  for (const std::string method : {"tsdf", "tsdf-wthr"}) {
    const Result r = run("fuse " + scene() + " --method " + method + " --voxel-mm 4 --truncation-mm 12 --inlier-model " +
                         model + " --observation-cache " + cache.string() + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("--inlier-model " + model + " is ignored: method " + method +
                            " uses no inlier model (the psdf methods do)"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("--observation-cache " + cache.string() + " is ignored: method " + method +
                            " keeps no observation maps (the psdf methods do)"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(std::filesystem::exists(cache));
  }
  const Result plain = run("fuse " + scene() + " --method tsdf --voxel-mm 4 --truncation-mm 12 --out " + out.string());
  ASSERT_EQ(plain.status, 0) << plain.output;
  EXPECT_EQ(plain.output.find("is ignored"), std::string::npos) << plain.output;
  EXPECT_EQ(plain.output.find("warning"), std::string::npos) << plain.output;
}

TEST_F(CliFuse, SnapshotsAfterTheGivenViewCounts) {
  const auto out = dir_->path() / "snap.ply";
  Result r = run("fuse " + scene() + " --voxel-mm 2 --truncation-mm 6 --snapshots 1,2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Mesh one = io::read_ply_mesh(dir_->path() / "snap_views1.ply");
  const Mesh two = io::read_ply_mesh(dir_->path() / "snap_views2.ply");
  const Mesh all = io::read_ply_mesh(out);
  // More views, more observed surface.
  EXPECT_LT(one.surface_area(), two.surface_area());
  EXPECT_LT(two.surface_area(), all.surface_area());
  r = run("fuse " + scene() + " --snapshots 0,x --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--snapshots"), std::string::npos) << r.output;
  // F11 (docs/reliability.md): a count past the selected views is refused before the fusion; the
  // count of all views (the final mesh) is accepted.
  const auto late = dir_->path() / "late.ply";
  for (const std::string& args : {std::string(" --snapshots 1,5"), std::string(" --views 0-1 --snapshots 3")}) {
    r = run("fuse " + scene() + args + " --out " + late.string());
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("error: --snapshots "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("views are selected (give view counts of at most "), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(late)) << args;
    EXPECT_FALSE(std::filesystem::exists(dir_->path() / "late_views1.ply")) << args;
  }
  r = run("fuse " + scene() + " --voxel-mm 2 --truncation-mm 6 --snapshots 4 --out " + late.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(late));
}

TEST_F(CliFuse, SavedVolumeResumesToTheSameResult) {
  const auto d = dir_->path();
  const std::string grid = " --voxel-mm 2 --truncation-mm 6";
  Result r = run("fuse " + scene() + grid + " --out " + (d / "all.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene() + grid + " --views 0-1 --save-volume " + (d / "v.bfv").string() + " --out " +
          (d / "first.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Resuming takes voxel size and truncation from the volume.
  r = run("fuse " + scene() + " --views 2-3 --load-volume " + (d / "v.bfv").string() + " --out " +
          (d / "resumed.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Mesh all = io::read_ply_mesh(d / "all.ply");
  const Mesh resumed = io::read_ply_mesh(d / "resumed.ply");
  EXPECT_EQ(all.vertices, resumed.vertices);
  EXPECT_EQ(all.triangles, resumed.triangles);
  r = run("fuse " + scene() + " --voxel-mm 1 --load-volume " + (d / "v.bfv").string() + " --out " + (d / "x.ply").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--voxel-mm"), std::string::npos) << r.output;
  r = run("fuse " + scene() + " --method psdf-const-tau --load-volume " + (d / "v.bfv").string() + " --out " +
          (d / "x.ply").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("v.bfv"), std::string::npos) << r.output;
}

// The volume records its update settings (volume format 2): a resume without the flags goes on with
// them (the same mesh as one run with them, which differs from the defaults'), and a flag that
// differs from a recorded setting is refused naming it, before anything is written.
TEST_F(CliFuse, SavedVolumeResumesWithItsOwnUpdateSettings) {
  const auto d = dir_->path();
  const std::string settings = " --voxel-mm 2 --truncation-mm 6 --max-weight 2 --sdf-distance incidence";
  Result r = run("fuse " + scene() + settings + " --out " + (d / "set_all.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene() + " --voxel-mm 2 --truncation-mm 6 --out " + (d / "default_all.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene() + settings + " --views 0-1 --save-volume " + (d / "set.bfv").string() + " --out " +
          (d / "set_first.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene() + " --views 2-3 --load-volume " + (d / "set.bfv").string() + " --out " +
          (d / "set_resumed.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Mesh all = io::read_ply_mesh(d / "set_all.ply");
  const Mesh resumed = io::read_ply_mesh(d / "set_resumed.ply");
  const Mesh defaults = io::read_ply_mesh(d / "default_all.ply");
  EXPECT_EQ(all.vertices, resumed.vertices);
  EXPECT_EQ(all.triangles, resumed.triangles);
  EXPECT_NE(all.vertices, defaults.vertices);  // the settings matter, so the resume did use them
  // The same values given again are fine.
  r = run("fuse " + scene() + " --views 2-3 --max-weight 2 --sdf-distance incidence --load-volume " +
          (d / "set.bfv").string() + " --out " + (d / "again.ply").string());
  EXPECT_EQ(r.status, 0) << r.output;
  for (const auto& [flag, named] : std::vector<std::pair<std::string, std::string>>{
           {" --max-weight 3", "--max-weight differs from the loaded volume's value 2"},
           {" --sdf-distance projective", "--sdf-distance differs from the loaded volume's value incidence"},
           {" --max-incidence-deg 60", "--max-incidence-deg differs from the loaded volume's value 75"}}) {
    r = run("fuse " + scene() + " --views 2-3" + flag + " --load-volume " + (d / "set.bfv").string() + " --out " +
            (d / "refused.ply").string());
    EXPECT_EQ(r.status, 2) << flag << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("set.bfv"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(d / "refused.ply")) << flag;
  }
  // A --config file's value counts as given: refused as well, naming the file (it was dropped
  // silently: the volume's value won).
  std::ofstream(d / "weight.json") << R"({"max_weight": 3.0})";
  r = run("fuse " + scene() + " --views 2-3 --config " + (d / "weight.json").string() + " --load-volume " +
          (d / "set.bfv").string() + " --out " + (d / "refused.ply").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--max-weight (3, set by the --config file "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("weight.json) differs from the loaded volume's value 2"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d / "refused.ply"));
  std::ofstream(d / "same.json") << R"({"max_weight": 2.0, "sdf_distance": "incidence"})";
  r = run("fuse " + scene() + " --views 2-3 --config " + (d / "same.json").string() + " --load-volume " +
          (d / "set.bfv").string() + " --out " + (d / "same.ply").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST_F(CliFuse, ConfigFileMapsOntoFlagsAndFlagsWin) {
  const auto config = dir_->path() / "fuse.json";
  std::ofstream(config) << R"({"voxel_size_mm": 2.0, "truncation_mm": 6.0, "views": "2"})";
  const auto out = dir_->path() / "config.ply";
  Result r = run("fuse " + scene() + " --config " + config.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf: 2 views"), std::string::npos) << r.output;
  r = run("fuse " + scene() + " --config " + config.string() + " --views 0,3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf: 2 views"), std::string::npos) << r.output;
  std::ofstream(config) << R"({"voxel_mm": 2.0})";
  r = run("fuse " + scene() + " --config " + config.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown key 'voxel_mm'"), std::string::npos) << r.output;
}

// F11 (docs/reliability.md): an integer key given a fraction ("threads": 1.5 was read as 1) or a
// number past the field's range is refused naming the file, the key and the value; an integer
// still works.
TEST_F(CliFuse, ConfigFileRefusesANonIntegerForAnIntegerKey) {
  const auto config = dir_->path() / "int.json";
  const auto out = dir_->path() / "int.ply";
  const std::string grid = R"("voxel_size_mm": 2.0, "truncation_mm": 6.0, "views": "2")";
  for (const auto& [json, error] : std::vector<std::pair<std::string, std::string>>{
           {R"("threads": 1.5)", "key 'threads' must be an integer (it is 1.5) (give a whole number, as --threads takes"},
           {R"("block_size": 8.0)", "key 'block_size' must be an integer (it is 8.0) (give a whole number, as "
                                    "--block-size takes"},
           {R"("threads": 5000000000)",
            "key 'threads' must be an integer from -2147483648 to 2147483647 (it is 5000000000)"}}) {
    std::ofstream(config) << "{" << grid << ", " << json << "}";
    const Result r = run("fuse " + scene() + " --config " + config.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << json << ": " << r.output;
    EXPECT_NE(r.output.find("error: " + config.string() + ": " + error), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  std::ofstream(config) << "{" << grid << R"(, "threads": 1, "block_size": 8})";
  const Result r = run("fuse " + scene() + " --config " + config.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf: 2 views"), std::string::npos) << r.output;
}

TEST_F(CliFuse, BadInputGivesClearErrorsAndKeepsExistingOutput) {
  const auto out = dir_->path() / "keep.ply";
  std::ofstream(out) << "precious";
  auto expect_error = [&](const std::string& args, const std::string& must_name) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(must_name), std::string::npos) << "expected '" << must_name << "' in: " << r.output;
    std::ifstream in(out);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(content, "precious") << "the existing output was touched by: " << args;
  };
  expect_error("fuse " + scene() + " --voxel-mm 0 --out " + out.string(), "--voxel-mm");
  expect_error("fuse " + scene() + " --voxel-mm -1 --out " + out.string(), "--voxel-mm");
  expect_error("fuse " + scene() + " --truncation-mm 0 --out " + out.string(), "--truncation-mm");
  expect_error("fuse " + scene() + " --method magic --out " + out.string(), "--method");
  expect_error("fuse " + scene() + " --views 99 --out " + out.string(), "--views");
  // F11 (docs/reliability.md): a view listed twice is refused, not fused twice.
  expect_error("fuse " + scene() + " --views 0,0 --out " + out.string(), "--views 0,0: view index 0 is selected twice");
  expect_error("fuse " + scene() + " --views 0-2,1 --out " + out.string(), "--views 0-2,1: view index 1 is selected twice");
  expect_error("fuse " + (dir_->path() / "nowhere").string() + " --out " + out.string(), "nowhere");
  // Issue 16 item 3: a memory budget the scene exceeds stops fusion naming the flag and the voxel.
  expect_error("fuse " + scene() + " --max-memory-mb 0.01 --out " + out.string(), "--max-memory-mb");
  expect_error("fuse " + scene() + " --max-memory-mb 0.01 --out " + out.string(), "0.5 mm voxels");
  expect_error("fuse " + scene() + " --max-memory-mb -5 --out " + out.string(), "--max-memory-mb");
  // F2 (docs/reliability.md): --colour-range is checked before the work, not after the mesh is written.
  for (const char* range : {"1", "nan,1", "1,0", "0.5,0.5", "0,inf", "0,1,2"})
    expect_error("fuse " + scene() + " --colour-by weight --colour-range " + range + " --out " + out.string(),
                 "--colour-range");
  expect_error("fuse " + scene() + " --colour-range 0,1 --out " + out.string(), "--colour-by");
  EXPECT_FALSE(std::filesystem::exists(dir_->path() / "keep_weight.ply"));

  // A corrupt depth PNG in a copy of the scene: the error names the file.
  const auto broken = dir_->path() / "broken";
  std::filesystem::copy(dir_->path() / "data", broken, std::filesystem::copy_options::recursive);
  const auto png = broken / "Analytic/Scene_1/Ensenso/Depth/DEPTH_view_2.png";
  std::ofstream(png, std::ios::binary | std::ios::trunc) << "\x89PNG garbage";
  expect_error("fuse " + (broken / "Analytic/Scene_1").string() + " --out " + out.string(), "DEPTH_view_2.png");
  // A pose that is not rigid.
  const auto json = broken / "Analytic/Scene_1/Ensenso/Depth/DEPTH_view_1.json";
  std::ofstream(json, std::ios::trunc) << R"({"cam_pose": [2,0,0,0, 0,1,0,0, 0,0,1,450, 0,0,0,1]})";
  expect_error("fuse " + (broken / "Analytic/Scene_1").string() + " --out " + out.string(), "DEPTH_view_1.json");
}

}  // namespace
}  // namespace binfuse
