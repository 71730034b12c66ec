// binfuse simulate end to end: a tiny low bin at quarter scale, `binfuse info` on it, and the bad
// inputs of issue 3 (exit status 2 and a message naming the parameter).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli_runner.h"
#include "test_support.h"

namespace {

using Result = binfuse::test::CliResult;
inline Result run(const std::string& args) { return binfuse::test::run_binfuse(args); }

TEST(SimulateCli, WritesAScaleThatInfoReadsAndRefusesToOverwrite) {
  binfuse::test::TempDir tmp;
  const std::string out = (tmp / "data").string();
  const std::string base = "simulate --out " + out + " --object Eye_bolt --bin low --parts 2 --views 2 --scale 0.25 --seed 3";
  const Result r = run(base);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Scene_1: 2 parts"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("zinc"), std::string::npos) << r.output;
  const Result info = run("info " + out + "/Eye_bolt/Scene_1");
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("realism"), std::string::npos) << info.output;
  const Result again = run(base);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(run(base + " --overwrite").status, 0);
}

TEST(SimulateCli, BadInputExitsWithStatus2AndNamesTheParameter) {
  binfuse::test::TempDir tmp;
  const std::string out = " --out " + (tmp / "d").string();
  const auto expect_error = [&](const std::string& args, const std::string& needle) {
    const Result r = run("simulate" + out + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << args << "\n" << r.output;
  };
  expect_error("--object Sprocket --views 1 --scale 0.25", "Sprocket");
  expect_error("--object Gear --views 0 --scale 0.25", "--views");
  expect_error("--object Gear --views 1 --scale 0", "--scale");
  expect_error("--object Gear --views 1 --scale -1", "--scale");
  expect_error("--model " + (tmp / "missing.stl").string() + " --views 1 --scale 0.25", "missing.stl");
  expect_error("--object Gear --bin medium --views 1 --scale 0.25", "--bin");
  // F11 (docs/reliability.md): an absurd part count is refused before a scene folder is made, naming
  // --parts (the library's num_parts), the part's default counts and the maximum (4 x 18 Gears).
  expect_error("--object Gear --parts 100000 --views 1 --scale 0.25",
               "error: --parts: 100000 parts of Gear do not fit a bin: at most 72 (4 times the 18 of a full bin) (use 0 "
               "for the default (18 in a full bin, 5 in a low bin) or at most 72)");
  expect_error("--object Gear --bin low --parts 73 --views 1 --scale 0.25", "error: --parts: 73 parts of Gear");
  expect_error("--object Gear --parts -1 --views 1 --scale 0.25", "error: --parts: the number of parts must be >= 0");
  EXPECT_FALSE(std::filesystem::exists(tmp / "d"));
}

// F11: more --views than the dome has gives all of the dome's views, with a warning on stderr
// naming --views and the dome's count (stdout, the scene summary, is as before).
TEST(SimulateCli, MoreViewsThanTheDomeHasWarns) {
  binfuse::test::TempDir tmp;
  const std::string args = "simulate --out " + (tmp / "d").string() +
                           " --object Eye_bolt --bin low --parts 2 --scale 0.1 --seed 3 --views ";
  const binfuse::test::CliResult stdout_only = binfuse::test::run_binfuse_stdout(args + "100", (tmp / "err.txt").string());
  const std::string& out = stdout_only.output;
  ASSERT_EQ(stdout_only.status, 0) << out;
  EXPECT_EQ(out.rfind("Scene_1: 2 parts, 42 views", 0), 0u) << out;
  EXPECT_EQ(out.find("warning"), std::string::npos) << out;
  std::ifstream err_file(tmp / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(err_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("--views 100: the dome of a low bin has 42 views; all 42 are simulated"), std::string::npos) << err;
  const Result all = run(args + "42 --overwrite");
  ASSERT_EQ(all.status, 0) << all.output;
  EXPECT_NE(all.output.find("Scene_1: 2 parts, 42 views"), std::string::npos) << all.output;
  EXPECT_EQ(all.output.find("warning"), std::string::npos) << all.output;
}

}  // namespace
