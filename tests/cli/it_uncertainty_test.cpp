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
  EXPECT_NE(r.output.find("error: --neighbours: N = 6 neighbours cannot support the quadric"), std::string::npos)
      << r.output;
  r = run(base + " --form median");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--form"), std::string::npos) << r.output;
  r = run(base + " --direction sideways");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--direction"), std::string::npos) << r.output;
  r = run(base + " --sigma-min-mm 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("error: --sigma-min-mm: the sigma floor must be a positive number"), std::string::npos)
      << r.output;
  r = run(base + " --max-window-radius-px 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("error: --max-window-radius-px: the kNN window radii must satisfy 1 <= initial <= largest <= 256 px (got 3, 0)"), std::string::npos) << r.output;
  r = run(base + " --view view_7");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("view_7"), std::string::npos) << r.output;
  r = run("uncertainty " + (dir_ / "nothing").string() + " --out " + out());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
}

// F11 (docs/reliability.md): --neighbours 100000 gave "sigma for 0 of 20480 points" and exit 0.
// A count no point can reach is refused naming --neighbours (beyond the largest window, before the
// scene is read; beyond the image, before any view is computed); one most points cannot reach
// warns on stderr with the count of points that got a sigma.
TEST_F(UncertaintyCli, ANeighbourCountNoPointCanReachIsRefusedAndOneFewReachWarns) {
  const std::string base = "uncertainty " + scene().string() + " --view view_0 --out " + out();
  Result r = run(base + " --neighbours 100000");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output, "error: --neighbours: N = 100000 neighbours cannot be found: the largest kNN window (65 x 65 "
                      "pixels, radius 32 px) holds at most 4225 points, so no point would get a sigma (use at most 4225 "
                      "neighbours (the default is 24), or a larger window radius (at most 256 px))\n");
  EXPECT_FALSE(std::filesystem::exists(out()));
  r = run(base + " --neighbours 30000 --max-window-radius-px 256");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output, "error: --neighbours: N = 30000 neighbours cannot be found in a 160x128 depth image: within the "
                      "largest kNN window (513 x 513 pixels) a point has at most 20480 pixels, so no point would get a "
                      "sigma (use at most 20480 neighbours (the default is 24))\n");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/SIGMA_view_0.tiff"));
  // The whole 49 x 49 window: only the 112 x 80 points at least 24 px from the border have it.
  const std::string err = (dir_ / "stderr.txt").string();
  r = binfuse::test::run_binfuse_stdout(base + " --neighbours 2401 --max-window-radius-px 24", err);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("view_0: sigma for 8960 of 20480 points"), std::string::npos) << r.output;
  std::ifstream in(err);
  const std::string warning((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(warning.find("view_0: --neighbours 2401: only 8960 of 20480 points got a sigma; 11520 had fewer than 2401 "
                         "valid points within the largest window (use fewer --neighbours (the default is 24) or a larger "
                         "--max-window-radius-px)"),
            std::string::npos)
      << warning;
  // The default count: no warning.
  r = binfuse::test::run_binfuse_stdout(base, err);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream again(err);
  const std::string none((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_EQ(none.find("--neighbours"), std::string::npos) << none;
}

}  // namespace
