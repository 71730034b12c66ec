// Integration: the paper's pipeline through the binfuse program on a small simulated scene:
// simulate -> train-inlier-model -> fuse with every method, and the PSDF's answers to bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "binfuse/io/ply.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

using Result = test::CliResult;
inline Result run(const std::string& args) { return test::run_binfuse(args); }

TEST(CliPsdf, SimulatedSceneFusesWithEveryMethod) {
  test::TempDir dir;
  const std::string root = (dir.path() / "sim").string();
  Result r = run("simulate --out " + root + " --object Gear --bin low --views 4 --scale 0.25 --seed 5");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string scene = root + "/Gear/Scene_1";
  const std::string model = (dir.path() / "model.json").string();
  r = run("train-inlier-model " + scene + " --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;

  // 1 mm voxels suit the 0.25 scale images (pixel footprint about 1.7 mm at 450 mm).
  const std::string common = " --voxel-mm 1 --truncation-mm 3 --inlier-model " + model;
  size_t tsdf_vertices = 0;
  for (const std::string method : {"tsdf", "psdf", "psdf-const-pi", "psdf-const-tau"}) {
    const auto out = dir.path() / (method + ".ply");
    r = run("fuse " + scene + " --method " + method + common + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << method << "\n" << r.output;
    EXPECT_NE(r.output.find(method + ": 4 views"), std::string::npos) << r.output;
    const Mesh mesh = io::read_ply_mesh(out);
    EXPECT_GT(mesh.num_triangles(), 100u) << method;
    if (method == "tsdf") {
      tsdf_vertices = mesh.num_vertices();
      EXPECT_EQ(mesh.vertex_attributes.count("weight"), 1u);
    } else {
      ASSERT_EQ(mesh.vertex_attributes.count("sigma"), 1u) << method;
      ASSERT_EQ(mesh.vertex_attributes.count("inlier_probability"), 1u) << method;
      // The convergence gate (SPEC §8): every vertex interpolates converged voxels.
      for (float p : mesh.vertex_attributes.at("inlier_probability")) ASSERT_GT(p, 0.3f) << method;
      for (float s : mesh.vertex_attributes.at("sigma")) ASSERT_LT(s, 0.5f) << method;
    }
  }
  EXPECT_GT(tsdf_vertices, 0u);

  // Bad input.
  const auto out = dir.path() / "bad.ply";
  // Without --inlier-model the built-in model (trained on the simulator's training split) is used.
  const auto builtin = dir.path() / "builtin.ply";
  r = run("fuse " + scene + " --method psdf --voxel-mm 1 --truncation-mm 3 --out " + builtin.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_GT(io::read_ply_mesh(builtin).num_triangles(), 100u);
  r = run("fuse " + scene + " --method psdf --inlier-model " + (dir.path() / "none.json").string() + " --out " +
          out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("none.json"), std::string::npos) << r.output;
  r = run("fuse " + scene + " --method psdf --kappa 0" + common + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("kappa"), std::string::npos) << r.output;
  // A negative tau floor is refused naming its flag (the library names min_tau_mm; main maps it).
  r = run("fuse " + scene + " --method psdf --min-tau-mm -0.2" + common + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--min-tau-mm: the tau floor must be >= 0 mm"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("min_tau_mm"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A saved PSDF volume records kappa and the tau floor (fusion/volume_parameters.h): resumed
  // without the flags it ends where one run with them ends; --kappa 10 on it is refused.
  const std::string settings = common + " --kappa 5 --min-tau-mm 0.3";
  const auto volume = dir.path() / "k.bfv";
  r = run("fuse " + scene + " --method psdf" + settings + " --out " + (dir.path() / "k_all.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene + " --method psdf" + settings + " --views 0-1 --save-volume " + volume.string() + " --out " +
          (dir.path() / "k_first.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("fuse " + scene + " --method psdf --inlier-model " + model + " --views 2-3 --load-volume " + volume.string() +
          " --out " + (dir.path() / "k_resumed.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Mesh all = io::read_ply_mesh(dir.path() / "k_all.ply");
  EXPECT_EQ(all.vertices, io::read_ply_mesh(dir.path() / "k_resumed.ply").vertices);
  EXPECT_NE(all.vertices, io::read_ply_mesh(dir.path() / "psdf.ply").vertices);  // kappa 10, no floor
  for (const auto& [flag, named] : std::vector<std::pair<std::string, std::string>>{
           {" --kappa 10", "k.bfv: --kappa differs from the loaded volume's value 5"},
           {" --min-tau-mm 0", "k.bfv: --min-tau-mm differs from the loaded volume's value 0.3"}}) {
    r = run("fuse " + scene + " --method psdf --inlier-model " + model + flag + " --views 2-3 --load-volume " +
            volume.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << flag << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace binfuse
