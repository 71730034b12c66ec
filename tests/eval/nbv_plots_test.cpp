// eval/nbv_plots: the files drawn from hand-made pooled curves (which bins and metrics get a plot),
// the picture's size, each series drawn in its colour, and the errors.
#include "binfuse/eval/nbv_plots.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

nlohmann::json point(double views, double completeness, const nlohmann::json& detection) {
  return {{"views", views}, {"completeness_pct", completeness}, {"detection_pct", detection}};
}

// Pixels of exactly this BGR colour (line_plot's first and second series colours).
int count_colour(const cv::Mat& img, const cv::Vec3b& bgr) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr ? 1 : 0;
  return n;
}

TEST(NbvPlots, OnePlotPerMetricAndBinWithNumbers) {
  test::TempDir dir;
  nlohmann::json pooled;
  // Full bins: nbv and dome with detection; low bins: nbv only, detection null everywhere.
  pooled["curves"]["nbv"]["full"] = {point(1, 40, 10.0), point(4, 60, 30.0), point(12, 80, 50.0)};
  pooled["curves"]["dome"]["full"] = {point(1, 40, 10.0), point(4, 50, 20.0), point(12, 70, nullptr)};
  pooled["curves"]["nbv"]["low"] = {point(1, 55, nullptr), point(4, 75, nullptr)};
  pooled["all_views"]["full"] = {{"completeness_pct", 90.0}, {"detection_pct", 45.0}};
  const auto img = dir.path() / "img";  // made by the call
  const auto files = write_nbv_plots(img, pooled, "nbv.json");
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], img / "nbv_completeness_full.png");
  EXPECT_EQ(files[1], img / "nbv_detection_full.png");
  EXPECT_EQ(files[2], img / "nbv_completeness_low.png");
  EXPECT_FALSE(std::filesystem::exists(img / "nbv_detection_low.png"));
  EXPECT_FALSE(std::filesystem::exists(img / "nbv_completeness_total.png"));
  const cv::Vec3b first(180, 119, 31), second(14, 127, 255), third(44, 160, 44);
  for (const auto& f : files) {
    const cv::Mat m = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << f;
    EXPECT_EQ(m.cols, 720);
    EXPECT_EQ(m.rows, 440);
    // The nbv polyline: more pixels of its colour than its legend swatch and markers (under 150)
    // could give; the line spans most of the 630 px plot width.
    EXPECT_GT(count_colour(m, first), 300) << f;
  }
  // Full bins: nbv, dome and the all-view line (the sixth colour); low bins: nbv alone (no all-view
  // value there).
  const cv::Vec3b all_views(75, 86, 140);
  const cv::Mat full = cv::imread(files[0].string(), cv::IMREAD_COLOR);
  EXPECT_GT(count_colour(full, second), 300);
  EXPECT_GT(count_colour(full, all_views), 300);
  EXPECT_EQ(count_colour(full, third), 0);  // no random series in this file
  const cv::Mat low = cv::imread(files[2].string(), cv::IMREAD_COLOR);
  EXPECT_EQ(count_colour(low, second), 0);
  EXPECT_EQ(count_colour(low, all_views), 0);
}

// A strategy keeps its colour when the strategies before it are missing: coverage alone is drawn
// in coverage's colour (the fourth), not the first.
TEST(NbvPlots, EachStrategyKeepsItsColour) {
  test::TempDir dir;
  nlohmann::json pooled;
  pooled["curves"]["coverage"]["total"] = {point(1, 40, nullptr), point(10, 80, nullptr)};
  const auto files = write_nbv_plots(dir.path(), pooled, "nbv.json");
  ASSERT_EQ(files.size(), 1u);
  const cv::Mat m = cv::imread(files[0].string(), cv::IMREAD_COLOR);
  EXPECT_GT(count_colour(m, cv::Vec3b(40, 39, 214)), 300);
  EXPECT_EQ(count_colour(m, cv::Vec3b(180, 119, 31)), 0);
}

TEST(NbvPlots, ResultsWithoutCurvesOrPointsAreRefusedNamingTheirFile) {
  test::TempDir dir;
  for (const nlohmann::json& bad : {nlohmann::json::object(), nlohmann::json{{"curves", 3}},
                                    nlohmann::json{{"curves", {{"nbv", {{"full", nlohmann::json::array()}}}}}}}) {
    try {
      write_nbv_plots(dir.path() / "img", bad, "nbv.json");
      ADD_FAILURE() << bad.dump() << " was drawn";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "nbv.json") << bad.dump();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "img"));  // nothing to draw: no folder made
  // A file where the folder should be: a binfuse::Error naming it (not a filesystem_error).
  nlohmann::json pooled;
  pooled["curves"]["nbv"]["full"] = {point(1, 40, nullptr), point(4, 60, nullptr)};
  const auto file = dir.path() / "a_file";
  { std::ofstream(file) << "x"; }
  try {
    write_nbv_plots(file, pooled, "nbv.json");
    ADD_FAILURE() << "a file as the folder was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.where().find(file.string()), std::string::npos) << e.what();
  }
  // Points without a numeric views are left out, not read.
  pooled["curves"]["nbv"]["full"].push_back({{"completeness_pct", 70.0}});
  pooled["curves"]["nbv"]["full"].push_back({{"views", "x"}, {"completeness_pct", 70.0}});
  EXPECT_EQ(write_nbv_plots(dir.path() / "img2", pooled, "nbv.json").size(), 1u);
}

}  // namespace
}  // namespace binfuse::eval
