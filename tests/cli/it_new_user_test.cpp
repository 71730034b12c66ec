// Integration: the binfuse program tried as a new user would (issue 14, item 6): a mistyped
// subcommand, "--views 0", output folders that do not exist yet, a gate that keeps nothing, a method
// named twice, confidence of a scene without pattern pairs. Each answer must say what, where and how
// to fix it, and output folders are created rather than refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "binfuse/io/ply.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using test::run_binfuse;

class CliNewUser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const auto r = run_binfuse("analytic-scene --out " + (dir_->path() / "data").string() + " --views 4 --scale 0.25");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string scene() { return (dir_->path() / "data/Analytic/Scene_1").string(); }
  static std::filesystem::path dir() { return dir_->path(); }
  static constexpr const char* kGrid = " --voxel-mm 2 --truncation-mm 6";
  static test::TempDir* dir_;
};
test::TempDir* CliNewUser::dir_ = nullptr;

TEST_F(CliNewUser, UnknownSubcommandNamesTheWordAndTheClosestSubcommand) {
  auto r = run_binfuse("fusee x");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: binfuse fusee: unknown subcommand 'fusee'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'binfuse fuse'?"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("A subcommand is required"), std::string::npos) << r.output;
  // One edit away from eval (a deletion), not from fuse.
  r = run_binfuse("-v evl " + scene());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("did you mean 'binfuse eval'?"), std::string::npos) << r.output;
  // A prefix of several subcommands names them all.
  r = run_binfuse("bench");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("did you mean 'binfuse bench-detect', 'binfuse bench-nbv' or 'binfuse bench-recon'?"),
            std::string::npos)
      << r.output;
  // No subcommand at all lists them; --help and a known subcommand after -v still work.
  r = run_binfuse("");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no subcommand given"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train-inlier-model"), std::string::npos) << r.output;
  r = run_binfuse("--help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Subcommands:"), std::string::npos) << r.output;
  r = run_binfuse("-v info " + scene());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("views         4"), std::string::npos) << r.output;
}

TEST_F(CliNewUser, ParseErrorsLookLikeEveryOtherError) {
  const std::string out = (dir() / "parse.ply").string();
  // A number that is none, an unknown flag, a missing required option: "error: ...", status 2.
  auto r = run_binfuse("fuse " + scene() + " --voxel-mm abc --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: binfuse fuse: Could not convert: --voxel-mm = abc"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(binfuse fuse --help lists the options)"), std::string::npos) << r.output;
  r = run_binfuse("fuse " + scene() + " --voxels 2 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: binfuse fuse:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--voxels"), std::string::npos) << r.output;
  r = run_binfuse("fuse " + scene());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: binfuse fuse: --out is required"), std::string::npos) << r.output;
  // A negative count no longer wraps around to 2^64 - 1 (it meant "never" for --convergence-every).
  r = run_binfuse("eval " + scene() + kGrid + " --methods tsdf --convergence-every -1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--convergence-every: '-1' is negative"), std::string::npos) << r.output;
  r = run_binfuse("report " + dir().string() + " --out " + (dir() / "r.html").string() + " --figure-scenes -2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--figure-scenes: '-2' is negative"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir() / "r.html"));
  // Help is no error.
  r = run_binfuse("eval --help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--convergence-every UINT=0"), std::string::npos) << r.output;
}

TEST_F(CliNewUser, ViewCountZeroIsRefusedAndPointsToTheFirstViewAlone) {
  const std::string out = (dir() / "views.ply").string();
  auto r = run_binfuse("fuse " + scene() + kGrid + " --views 0 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --views 0:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0-0 for the view with index 0"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // What the hint says works: one view.
  r = run_binfuse("fuse " + scene() + kGrid + " --views 0-0 --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf: 1 views"), std::string::npos) << r.output;
}

TEST_F(CliNewUser, OutputFoldersAreCreated) {
  // eval --mesh-dir: <method>.ply in a folder that does not exist yet.
  const auto meshes = dir() / "new" / "meshes";
  auto r = run_binfuse("eval " + scene() + kGrid + " --methods tsdf --mesh-dir " + meshes.string());
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(meshes / "tsdf.ply"));
  EXPECT_GT(io::read_ply_mesh(meshes / "tsdf.ply").num_triangles(), 1000u);
  // fuse --out in a new folder.
  const auto out = dir() / "new" / "fused" / "mesh.ply";
  r = run_binfuse("fuse " + scene() + kGrid + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(io::read_ply_mesh(out).num_triangles(), 1000u);
  // A file where the folder should be is refused, naming the option.
  std::ofstream(dir() / "a_file") << "x";
  r = run_binfuse("eval " + scene() + kGrid + " --methods tsdf --mesh-dir " + (dir() / "a_file").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--mesh-dir"), std::string::npos) << r.output;
  r = run_binfuse("fuse " + scene() + kGrid + " --out " + (dir() / "a_file" / "m.ply").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
}

TEST_F(CliNewUser, AVoxelSizeInMetresIsRefusedInsteadOfRunningForever) {
  // --voxel-mm 0.0005 (0.5 mm written in metres) with the default 1.5 mm truncation: 3000 voxels
  // per ray. Refused at once, naming the flag; the output is not written.
  const auto out = dir() / "metres.ply";
  const auto r = run_binfuse("fuse " + scene() + " --voxel-mm 0.0005 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --voxel-mm: the truncation band is 3000 voxels deep (a truncation of 1.5 mm over "
                          "voxels of 0.0005 mm)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("in millimetres"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(CliNewUser, AnEmptyMeshIsWarnedAbout) {
  // W_thr = 100 observations with 4 views keeps no voxel.
  const auto out = dir() / "empty.ply";
  auto r = run_binfuse("fuse " + scene() + kGrid + " --method tsdf-wthr --weight-threshold 100 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf-wthr: 4 views"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" 0 vertices"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning: the mesh is empty"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("W_thr 100 with 4 views"), std::string::npos) << r.output;
  // W_thr = 3 of 4 views keeps surface and says nothing.
  r = run_binfuse("fuse " + scene() + kGrid + " --method tsdf-wthr --weight-threshold 3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(io::read_ply_mesh(out).num_vertices(), 0u);
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

TEST_F(CliNewUser, AMethodListedTwiceIsRefused) {
  const auto json = dir() / "twice.json";
  const auto r = run_binfuse("eval " + scene() + kGrid + " --methods tsdf,tsdf-wthr,tsdf --json " + json.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("method 'tsdf' is listed twice"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(json));
}

TEST_F(CliNewUser, ConfidenceOfASceneWithoutPatternPairsFails) {
  // The analytic bin has depth maps but no stereo pattern images: nothing to compute.
  const auto out = dir() / "confidence";
  const auto r = run_binfuse("confidence " + scene() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("none of the scene's 4 views has a stereo pattern pair"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "confidence_report.json"));
}

TEST_F(CliNewUser, MethodNamesDefaultsAndFlagsComeFromTheLibrarysTables) {
  // The library's error names its field (sigma_threshold_mm); the CLI answers with the flag.
  const std::string out = (dir() / "m.ply").string();
  auto r = run_binfuse("fuse " + scene() + kGrid + " --sigma-threshold-mm -1 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --sigma-threshold-mm: sigma threshold must be positive"), std::string::npos)
      << r.output;
  r = run_binfuse("fuse " + scene() + " --voxel-mm 0 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --voxel-mm: voxel size"), std::string::npos) << r.output;
  // An unknown method, on the command line or in a config file, names the word and the known names.
  r = run_binfuse("fuse " + scene() + " --method psdf-const-sigma --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--method: unknown fusion method 'psdf-const-sigma'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tsdf, tsdf-wthr, psdf, psdf-const-pi, psdf-const-tau"), std::string::npos) << r.output;
  const auto config = dir() / "method.json";
  std::ofstream(config) << R"({"method": "magic"})";
  r = run_binfuse("fuse " + scene() + kGrid + " --config " + config.string() + " --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("method: unknown fusion method 'magic'"), std::string::npos) << r.output;
  std::ofstream(config, std::ios::trunc) << R"({"method": "tsdf-wthr"})";
  r = run_binfuse("fuse " + scene() + kGrid + " --config " + config.string() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("tsdf-wthr: 4 views"), std::string::npos) << r.output;
  // The one kappa default, SPEC §7's 10, in every subcommand's help.
  for (const std::string sub : {"fuse", "eval", "bench-recon"}) {
    r = run_binfuse(sub + " --help");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("--kappa FLOAT=10 "), std::string::npos) << sub << "\n" << r.output;
  }
}

}  // namespace
}  // namespace binfuse
