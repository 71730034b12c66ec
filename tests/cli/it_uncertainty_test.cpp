// binfuse uncertainty end to end on a ROBI-layout scene written here by hand (not by binfuse's
// writer): a plane at 450 mm with one pixel lifted 5 mm towards the camera, and the bad inputs
// (exit status 2 with a message naming the parameter).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"
#include "ensenso_eighth_scale.h"
#include "test_support.h"

namespace {

using Result = binfuse::test::CliResult;
inline Result run(const std::string& args) { return binfuse::test::run_binfuse(args); }
using binfuse::test::write_ensenso_eighth_scale_cameras;
using binfuse::test::write_text;

class UncertaintyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    write_ensenso_eighth_scale_cameras(dir_);  // the Ensenso at 1/8 scale, as ../shared/data/robi-sample
    write_text(scene() / "Ensenso/list.txt", "view_0\nview_1\n");
    cv::Mat_<uint16_t> depth(128, 160, uint16_t{14400});  // 450 mm / 0.03125
    depth(60, 80) = static_cast<uint16_t>((450.0 - 5.0) / 0.03125);
    std::filesystem::create_directories(scene() / "Ensenso/Depth");
    for (const char* v : {"view_0", "view_1"}) {
      cv::imwrite((scene() / "Ensenso/Depth" / (std::string("DEPTH_") + v + ".png")).string(), depth);
      write_text(scene() / "Ensenso/Depth" / (std::string("DEPTH_") + v + ".json"),
                 "{\"cam_pose\": [1,0,0,0, 0,-1,0,0, 0,0,-1,450, 0,0,0,1]}");
    }
  }
  std::filesystem::path scene() const { return dir_ / "Obj/Scene_1"; }
  std::string out() const { return (dir_ / "out").string(); }
  binfuse::test::TempDir tmp_;
  std::filesystem::path dir_ = tmp_.path();
};

TEST_F(UncertaintyCli, WritesSigmaMapsThatFindTheLiftedPixel) {
  const Result r = run("uncertainty " + scene().string() + " --view view_1 --out " + out());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("view_1: sigma for 20480 of 20480 points"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/SIGMA_view_0.tiff"));  // not selected
  const cv::Mat sigma = cv::imread((dir_ / "out/SIGMA_view_1.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(sigma.type(), CV_32FC1);
  ASSERT_EQ(sigma.size(), cv::Size(160, 128));
  EXPECT_FLOAT_EQ(sigma.at<float>(10, 10), 0.05f);  // plane: the default floor
  EXPECT_GT(sigma.at<float>(60, 80), 2.5f);         // the 5 mm outlier
  const cv::Mat png = cv::imread((dir_ / "out/SIGMA_view_1.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(png.type(), CV_8UC3);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out/uncertainty_report.json"));
  for (const auto& e : std::filesystem::directory_iterator(dir_ / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();

  const Result paper = run("uncertainty " + scene().string() + " --form paper --out " + out());
  ASSERT_EQ(paper.status, 0) << paper.output;
  EXPECT_NE(paper.output.find("negative clamped"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out/SIGMA_view_0.tiff"));

  const Result depth = run("uncertainty " + scene().string() + " --direction depth --view view_0 --out " + out());
  ASSERT_EQ(depth.status, 0) << depth.output;
  std::ifstream report(dir_ / "out/uncertainty_report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"direction\": \"depth\""), std::string::npos) << text;
  const cv::Mat sigma_depth = cv::imread((dir_ / "out/SIGMA_view_0.tiff").string(), cv::IMREAD_UNCHANGED);
  EXPECT_GT(sigma_depth.at<float>(60, 80), 2.5f);
}

TEST_F(UncertaintyCli, BadInputExitsWithTwoAndSaysWhy) {
  const std::string base = "uncertainty " + scene().string() + " --out " + out();
  Result r = run(base + " --neighbours 6");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("neighbours"), std::string::npos) << r.output;
  r = run(base + " --form median");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--form"), std::string::npos) << r.output;
  r = run(base + " --direction sideways");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--direction"), std::string::npos) << r.output;
  r = run(base + " --sigma-min-mm 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("sigma_min_mm"), std::string::npos) << r.output;
  r = run(base + " --view view_7");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("view_7"), std::string::npos) << r.output;
  r = run("uncertainty " + (dir_ / "nothing").string() + " --out " + out());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
}

}  // namespace
