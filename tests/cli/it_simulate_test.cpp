// binfuse simulate end to end: a tiny low bin at quarter scale, `binfuse info` on it, and the bad
// inputs of issue 3 (exit status 2 and a message naming the parameter).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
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
}

}  // namespace
