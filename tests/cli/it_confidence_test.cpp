// binfuse confidence / train-inlier-model end to end on files written here: a random-dot pair
// with a known shift, and the bad inputs of issue 4 (exit status 2 and a clear message).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "test_support.h"

namespace {

using Result = binfuse::test::CliResult;
inline Result run(const std::string& args) { return binfuse::test::run_binfuse(args); }

class ConfidenceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> d(0, 255);
    cv::Mat_<uint8_t> left(60, 100), right(60, 100);
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 100; ++x) left(y, x) = static_cast<uint8_t>(d(rng));
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 100; ++x) right(y, x) = left(y, std::min(99, x + 5));  // shift 5
    cv::imwrite(path("L.png"), left);
    cv::imwrite(path("R.png"), right);
    cv::Mat colour;
    cv::cvtColor(right, colour, cv::COLOR_GRAY2BGR);
    colour.forEach<cv::Vec3b>([](cv::Vec3b& p, const int*) { p[0] = static_cast<uint8_t>(p[0] / 2); });
    cv::imwrite(path("Rcolour.png"), colour);
    cv::imwrite(path("small.png"), cv::Mat_<uint8_t>(50, 100, uint8_t{0}));
    cv::Mat_<uint16_t> disp(60, 100, uint16_t{20});  // 5 px at scale 0.25
    cv::imwrite(path("D.png"), disp);
    cv::imwrite(path("Dsmall.png"), cv::Mat_<uint16_t>(30, 100, uint16_t{20}));
    cv::imwrite(path("Dzero.png"), cv::Mat_<uint16_t>(60, 100, uint16_t{0}));
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string pair(const std::string& right = "R.png") const {
    return "confidence --left " + path("L.png") + " --right " + path(right);
  }
  binfuse::test::TempDir dir_;
};

TEST_F(ConfidenceCli, PairWithDisparityWritesConfidenceAndCostCurve) {
  const Result r = run(pair() + " --disparity " + path("D.png") + " --disparity-scale 0.25 --out " +
                       path("c.tiff") + " --cost-curve 50,30 --figure " + path("f.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat c = cv::imread(path("c.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(c.type(), CV_32F);
  EXPECT_GT(c.at<float>(30, 50), 0.9f);
  EXPECT_NE(r.output.find("shift,cost,local_minimum,assigned"), std::string::npos);
  EXPECT_NE(r.output.find("\n5,0.000000,1,1"), std::string::npos) << r.output;
  EXPECT_FALSE(cv::imread(path("f.png")).empty());
}

TEST_F(ConfidenceCli, ColourIsConvertedWithAWarning) {
  const Result r = run(pair("Rcolour.png") + " --disparity " + path("D.png") +
                       " --disparity-scale 0.25 --out " + path("c.tiff"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("converted to grey"), std::string::npos) << r.output;
  // The warning goes to stderr: stdout (here, with --cost-curve, a CSV) carries results only.
  const binfuse::test::CliResult stdout_only = binfuse::test::run_binfuse_stdout(
      pair("Rcolour.png") + " --disparity " + path("D.png") + " --disparity-scale 0.25 --out " + path("c.tiff") +
          " --cost-curve 50,30",
      "/dev/null");
  const std::string& out = stdout_only.output;
  ASSERT_EQ(stdout_only.status, 0) << out;
  EXPECT_EQ(out.find("converted to grey"), std::string::npos) << out;
  EXPECT_EQ(out.rfind("shift,cost,local_minimum,assigned", 0), 0u) << out;
}

TEST_F(ConfidenceCli, BadInputExitsWithStatus2AndSaysWhy) {
  const std::string d = " --disparity " + path("D.png") + " --disparity-scale 0.25 --out " + path("x.tiff");
  Result r = run(pair("small.png") + d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("100x60"), std::string::npos) << r.output;  // sizes named
  r = run(pair() + " --disparity " + path("Dsmall.png") + " --out " + path("x.tiff"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("disparity"), std::string::npos) << r.output;
  r = run(pair() + " --disparity " + path("Dzero.png") + " --out " + path("x.tiff"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("empty"), std::string::npos) << r.output;
  r = run(pair() + d + " --min-shift 9 --max-shift 3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("empty"), std::string::npos) << r.output;
  r = run(pair() + d + " --window 81");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("larger than the image"), std::string::npos) << r.output;
  r = run(pair() + " --out " + path("x.tiff"));
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::filesystem::exists(path("x.tiff")));
  r = run(pair() + " --depth " + path("D.png") + " --out " + path("x.tiff"));  // no camera
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--camera"), std::string::npos) << r.output;
}

// F1 (docs/reliability.md): pair mode checks every option and output path, reads every input and
// computes every result before it writes the first file, so an error leaves an existing --out as it
// was (it used to be replaced before --model, --report, the ground truth or --figure were looked at).
TEST_F(ConfidenceCli, AnErrorLeavesAnExistingOutputAsItWas) {
  const std::string good = pair() + " --disparity " + path("D.png") + " --disparity-scale 0.25 --out " + path("old.tiff");
  std::ofstream(path("file")) << "a file, not a folder";
  std::ofstream(path("truncated.json")) << "{\"kind\": ";
  auto content = [](const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string pi = " --out-probability " + path("pi.tiff");
  for (const std::string& bad :
       {std::string(" --model builtin"), pi, " --model " + path("missing.json") + pi, " --model " + path("truncated.json") + pi,
        " --model builtin --out-probability " + path("pi.png"), " --model builtin --out-probability " + path("file/pi.tiff"),
        " --report " + path("r.json"), " --report " + path("r.json") + " --gt-disparity " + path("Dsmall.png"),
        " --report " + path("r.json") + " --gt-disparity " + path("missing.png"),
        " --report " + path("r.json") + " --gt-disparity " + path("Dzero.png"),  // no pixel to evaluate
        " --report " + path("file/r.json") + " --gt-disparity " + path("D.png"), " --figure " + path("file/f.png"),
        " --figure " + path("f.jpg"), " --gt-depth " + path("D.png")}) {
    std::ofstream(path("old.tiff"), std::ios::trunc) << "OLD";
    const Result r = run(good + bad);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << bad << "\n" << r.output;
    EXPECT_EQ(content(path("old.tiff")), "OLD") << "--out was replaced by: " << bad << "\n" << r.output;
    for (const char* other : {"pi.tiff", "r.json", "f.png", "f.jpg"})
      EXPECT_FALSE(std::filesystem::exists(path(other))) << other << " written by: " << bad;
  }
  const Result r = run(good + pi + " --model builtin --report " + path("r.json") + " --gt-disparity " + path("D.png") +
                       " --figure " + path("f.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(cv::imread(path("old.tiff"), cv::IMREAD_UNCHANGED).type(), CV_32F);
  for (const char* written : {"pi.tiff", "r.json", "f.png"}) EXPECT_TRUE(std::filesystem::exists(path(written))) << written;
}

// F12, F7 (docs/reliability.md): the messages name the file or the flag and say what is wrong.
TEST_F(ConfidenceCli, MessagesNameTheFileAndWhatIsWrong) {
  std::ofstream(path("left.yml")) << "depth_unit: 0.03125\nwidth: 100\nheight: 60\nfx: 100\nfy: 100\ncx: 50\ncy: 30\n"
                                     "baseline: 100\ndisparity_shift: 0\n";
  cv::imwrite(path("depth.png"), cv::Mat_<uint16_t>(60, 100, uint16_t{64000}));  // 2000 mm: shift 5
  cv::imwrite(path("depth_small.png"), cv::Mat_<uint16_t>(64, 80, uint16_t{64000}));
  cv::imwrite(path("gt_nan.tiff"), cv::Mat_<float>(60, 100, std::numeric_limits<float>::quiet_NaN()));
  const std::string camera = " --camera " + path("left.yml");
  // --depth of another size than the camera: the file is named (it used to be just "depth").
  Result r = run(pair() + camera + " --depth " + path("depth_small.png") + " --out " + path("x.tiff"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + path("depth_small.png") + ": depth image is 80x64 but the camera is 100x60"),
            std::string::npos) << r.output;
  // A ground truth with no valid pixel says so (it used to be "sparsification: no pixels to evaluate").
  r = run(pair() + camera + " --depth " + path("depth.png") + " --gt-depth " + path("gt_nan.tiff") + " --report " +
          path("r.json") + " --out " + path("x.tiff"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + path("gt_nan.tiff") + ": the ground truth has no valid pixels"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("x.tiff")));
  ASSERT_EQ(run(pair() + camera + " --depth " + path("depth.png") + " --out " + path("x.tiff")).status, 0);
  // Scene mode: an --out that is a file is named with the flag before the scene is read (F7; it
  // used to be "filesystem error: cannot create directories: Not a directory [path]").
  std::ofstream(path("file")) << "a file";
  r = run("confidence " + path("no_scene") + " --out " + path("file"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --out " + path("file") + ": the output folder is a file, not a folder (give"),
            std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << r.output;
  // train-inlier-model --out <folder>: said before the training (it used to be a failed rename).
  std::filesystem::create_directories(path("folder"));
  r = run("train-inlier-model " + dir_.path().string() + " --out " + path("folder"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --out " + path("folder") + ": the output path is a folder"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("rename"), std::string::npos) << r.output;
}

// A float TIFF of one uncompressed strip, its directory (IFD) right after the header, as other tools
// write it (OpenCV puts the directory last): every pixel `value`.
std::string float_tiff_directory_first(int width, int height, float value) {
  std::string b = "II*";
  const auto put = [&b](uint32_t v, int bytes) {
    for (int k = 0; k < bytes; ++k) b.push_back(static_cast<char>(v >> (8 * k) & 0xff));
  };
  b.push_back('\0');
  put(8, 4);
  const uint32_t entries = 10, data = 8 + 2 + entries * 12 + 4;
  const auto w = static_cast<uint32_t>(width), h = static_cast<uint32_t>(height);
  put(entries, 2);
  for (const std::array<uint32_t, 3>& e : std::vector<std::array<uint32_t, 3>>{
           {256, 4, w}, {257, 4, h}, {258, 3, 32}, {259, 3, 1}, {262, 3, 1}, {273, 4, data},  // pixels at `data`
           {277, 3, 1}, {278, 4, h}, {279, 4, w * h * 4}, {339, 3, 3}}) {                      // float samples
    put(e[0], 2);
    put(e[1], 2);
    put(1, 4);
    put(e[2], 4);  // a SHORT's value in the first two bytes (little endian)
  }
  put(0, 4);
  uint32_t bits = 0;
  std::memcpy(&bits, &value, 4);
  for (uint32_t k = 0; k < w * h; ++k) put(bits, 4);
  return b;
}

// F13 for TIFF (docs/reliability.md): a float disparity TIFF whose strip runs past the end of the
// file (cut to 300 bytes) is refused naming the file, and binfuse's error is the first line: OpenCV
// printed "[ WARN:0@…] … TIFFReadEncodedStrip …" and "imdecode_(''): can't read data: …" before it.
TEST_F(ConfidenceCli, ATruncatedFloatTiffIsNamedWithNothingPrintedBefore) {
  const std::string whole = float_tiff_directory_first(100, 60, 20.0f);  // 5 px at scale 0.25
  std::ofstream(path("D.tiff"), std::ios::binary) << whole;
  std::ofstream(path("Dcut.tiff"), std::ios::binary) << whole.substr(0, 300);
  Result r = run(pair() + " --disparity " + path("D.tiff") + " --disparity-scale 0.25 --out " + path("c.tiff"));
  ASSERT_EQ(r.status, 0) << r.output;  // the whole file is a valid disparity map
  for (const char* flag : {" --disparity ", " --gt-disparity "}) {
    const std::string disparity = flag[3] == 'g' ? " --disparity " + path("D.tiff") + " --report " + path("r.json") : "";
    r = run(pair() + disparity + flag + path("Dcut.tiff") + " --disparity-scale 0.25 --out " + path("x.tiff"));
    EXPECT_EQ(r.status, 2) << flag << r.output;
    EXPECT_EQ(r.output.rfind("error: " + path("Dcut.tiff") +
                                 ": disparity image is truncated or corrupt: its strip 0 of 1 needs 24000 bytes from "
                                 "byte 134 but the file has 166 left (regenerate or re-download the file)\n",
                             0),
              0u)
        << flag << r.output;
    EXPECT_EQ(r.output.find("TIFF"), std::string::npos) << flag << r.output;
    EXPECT_FALSE(std::filesystem::exists(path("x.tiff")));
  }
}

TEST_F(ConfidenceCli, TrainInlierModelRejectsUnknownFolders) {
  const Result r = run("train-inlier-model " + dir_.path().string() + " --out " + path("m.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("neither a ROBI scene"), std::string::npos) << r.output;
}

TEST(ConfidenceCliRealdata, RobiSceneWritesEveryViewAndAReport) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample/Zigzag/Scene_1");
  binfuse::test::TempDir dir;
  const auto scene = binfuse::test::shared_data() / "robi-sample/Zigzag/Scene_1";
  Result r = run("confidence " + scene.string() + " --model builtin --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"CONF_view_0.tiff", "CONF_view_1.tiff", "PI_view_0.tiff", "confidence_report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  const cv::Mat c = cv::imread((dir / "out/CONF_view_0.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(c.type(), CV_32F);
  // The sample is a dot-textured plane whose depth is exact: most pixels are confident.
  cv::Mat finite = c == c;
  EXPECT_GT(cv::mean(c, finite)[0], 0.6);
  // Its raw depth equals its GT depth: no outliers, so training must refuse with a clear message.
  r = run("train-inlier-model " + scene.string() + " --truth sprayed --out " + (dir / "m.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("outliers"), std::string::npos) << r.output;
}

TEST(ConfidenceCliRealdata, TrainOnMiddleburyAndApply) {
  BINFUSE_REQUIRE_SHARED_DATA("stereo/middlebury2003/cones");
  binfuse::test::TempDir dir;
  const auto m = binfuse::test::shared_data() / "stereo/middlebury2003";
  Result r = run("train-inlier-model " + (m / "cones").string() + " --out " + (dir / "model.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("confidence --left " + (m / "teddy/im2.png").string() + " --right " + (m / "teddy/im6.png").string() +
          " --match-sgbm --min-shift 0 --max-shift 63 --out " + (dir / "c.tiff").string() + " --model " +
          (dir / "model.json").string() + " --out-probability " + (dir / "pi.tiff").string() +
          " --gt-disparity " + (m / "teddy/disp2.png").string() + " --disparity-scale 0.25 --report " +
          (dir / "r.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat pi = cv::imread((dir / "pi.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pi.type(), CV_32F);
  double lo = 0, hi = 0;
  cv::Mat finite = pi == pi;  // NaN != NaN
  cv::minMaxLoc(pi, &lo, &hi, nullptr, nullptr, finite);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(hi, 0.9);  // confident pixels map to a high inlier probability
}

}  // namespace
