#include "binfuse/io/depth_png.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;
constexpr double kUnit = 0.03125;  // ROBI

void expect_error_naming(const std::function<void()>& f, const std::string& file) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

TEST(DepthPng, WritesRoundedUnitsAndReadsMillimetres) {
  test::TempDir tmp;
  DepthImage d(2, 3, 0.0f);
  d(0, 0) = 450.0f;       // 14400 units exactly
  d(0, 1) = 450.01f;      // 14400.32 -> 14400
  d(0, 2) = 0.02f;        // 0.64 units -> 1 (stays valid)
  d(1, 0) = 2047.96875f;  // 65535 units, the largest storable
  d(1, 1) = 0.0f;
  d(1, 2) = 100.015625f;  // 3200.5 -> 3201 (round half away from zero)
  write_depth_png(tmp / "d.png", d, kUnit);
  // Independent check of the stored values with OpenCV's decoder.
  const cv::Mat raw = cv::imread((tmp / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 0), 14400);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 14400);
  EXPECT_EQ(raw.at<uint16_t>(0, 2), 1);
  EXPECT_EQ(raw.at<uint16_t>(1, 0), 65535);
  EXPECT_EQ(raw.at<uint16_t>(1, 1), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 2), 3201);
  const DepthImage back = read_depth_png(tmp / "d.png", kUnit);
  ASSERT_EQ(back.rows, 2);
  ASSERT_EQ(back.cols, 3);
  EXPECT_EQ(back(0, 0), 450.0f);
  EXPECT_EQ(back(0, 1), 450.0f);
  EXPECT_EQ(back(0, 2), 0.03125f);
  EXPECT_EQ(back(1, 0), 2047.96875f);
  EXPECT_EQ(back(1, 1), 0.0f);
  EXPECT_EQ(back(1, 2), 3201 * 0.03125f);
}

TEST(DepthPng, RoundTripOfStorableDepthsIsBitExact) {
  test::TempDir tmp;
  cv::RNG rng(7);
  DepthImage d(37, 53);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      d(r, c) = rng.uniform(0, 4) == 0 ? 0.0f : static_cast<float>(rng.uniform(1, 65536) * kUnit);
  write_depth_png(tmp / "d.png", d, kUnit);
  const DepthImage back = read_depth_png(tmp / "d.png", kUnit);
  EXPECT_EQ(cv::norm(d, back, cv::NORM_INF), 0.0);
}

TEST(DepthPng, InvalidDepthsAreWrittenAsZeroAndCounted) {
  test::TempDir tmp;
  DepthImage d(1, 5);
  d(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d(0, 1) = -5.0f;
  d(0, 2) = std::numeric_limits<float>::infinity();
  d(0, 3) = 0.0f;
  d(0, 4) = 500.0f;
  const DepthStatistics s = depth_statistics(d);
  EXPECT_EQ(s.non_finite, 2u);
  EXPECT_EQ(s.negative, 1u);
  EXPECT_EQ(s.zero, 1u);
  EXPECT_EQ(s.valid, 1u);
  EXPECT_EQ(s.total(), 5u);
  write_depth_png(tmp / "d.png", d, kUnit);
  const DepthImage back = read_depth_png(tmp / "d.png", kUnit);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(back(0, c), 0.0f);
  EXPECT_EQ(back(0, 4), 500.0f);
  const DepthImage clean = sanitize_depth(d);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(clean(0, c), 0.0f);
  EXPECT_EQ(clean(0, 4), 500.0f);
}

TEST(DepthPng, DepthBeyond65535UnitsIsAnErrorAndLeavesNoFile) {
  test::TempDir tmp;
  DepthImage d(2, 2, 100.0f);
  d(1, 1) = 2048.0f;  // 65536 units
  expect_error_naming([&] { write_depth_png(tmp / "far.png", d, kUnit); }, "far.png");
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  // The same depth fits with a 1 mm unit.
  write_depth_png(tmp / "far.png", d, 1.0);
  EXPECT_EQ(read_depth_png(tmp / "far.png", 1.0)(1, 1), 2048.0f);
}

TEST(DepthPng, AllZeroImageIsAllowed) {
  test::TempDir tmp;
  write_depth_png(tmp / "empty.png", DepthImage(4, 4, 0.0f), kUnit);
  EXPECT_EQ(cv::countNonZero(read_depth_png(tmp / "empty.png", kUnit)), 0);
}

TEST(DepthPng, BadFilesAreErrorsNamingTheFile) {
  test::TempDir tmp;
  expect_error_naming([&] { read_depth_png(tmp / "missing.png", kUnit); }, "missing.png");
  // Garbage header.
  std::ofstream(tmp / "garbage.png") << "this is not a png at all";
  expect_error_naming([&] { read_depth_png(tmp / "garbage.png", kUnit); }, "garbage.png");
  // Truncated: a valid PNG cut in half.
  DepthImage d(64, 64);
  cv::randu(d, 1.0f, 2000.0f);
  write_depth_png(tmp / "full.png", d, kUnit);
  std::string bytes = read_file_bytes(tmp / "full.png", "test");
  bytes.resize(bytes.size() / 2);
  write_bytes_atomically(tmp / "truncated.png", bytes);
  expect_error_naming([&] { read_depth_png(tmp / "truncated.png", kUnit); }, "truncated.png");
  // Only the signature.
  write_bytes_atomically(tmp / "signature.png", bytes.substr(0, 8));
  expect_error_naming([&] { read_depth_png(tmp / "signature.png", kUnit); }, "signature.png");
  // 8-bit image where a 16-bit depth is expected.
  cv::imwrite((tmp / "eight.png").string(), cv::Mat(4, 4, CV_8UC1, cv::Scalar(7)));
  expect_error_naming([&] { read_depth_png(tmp / "eight.png", kUnit); }, "eight.png");
  // Bad unit.
  expect_error_naming([&] { read_depth_png(tmp / "full.png", 0.0); }, "full.png");
}

// A random depth PNG (d.png) and gray BMP / PNG (g.bmp, g.png) of the given size in tmp.
void write_random_images(const test::TempDir& tmp, int rows, int cols) {
  DepthImage d(rows, cols);
  cv::randu(d, 1.0f, 2000.0f);
  write_depth_png(tmp / "d.png", d, kUnit);
  GrayImage g(rows, cols);
  cv::randu(g, 0, 256);
  write_gray_image(tmp / "g.bmp", g);
  write_gray_image(tmp / "g.png", g);
}

// A truncated PNG or BMP is refused by its structure before the decoder sees it (docs/reliability.md
// F13): binfuse's error names the file and says what to do, and nothing else comes before it on
// stderr (no "libpng error: …", no "imdecode_(''): can't read header …").
TEST(DepthPng, TruncatedFilesAreRefusedBeforeTheDecoderPrintsAnything) {
  test::TempDir tmp;
  write_random_images(tmp, 32, 48);
  size_t cases = 0;
  for (const char* name : {"d.png", "g.png", "g.bmp"}) {
    const std::string original = read_file_bytes(tmp / name, "test");
    // Cut inside the headers, inside the first chunk / the pixels, and just before the end.
    for (const size_t keep : {size_t{2}, size_t{9}, size_t{20}, size_t{40}, original.size() / 2, original.size() - 1}) {
      const fs::path cut = tmp / ("cut_" + std::to_string(keep) + "_" + name);
      write_bytes_atomically(cut, original.substr(0, keep));
      ::testing::internal::CaptureStderr();
      std::string message;
      try {
        if (name[0] == 'd') read_depth_png(cut, kUnit);
        else read_gray_image(cut);
      } catch (const Error& e) {
        message = e.what();
      }
      const std::string noise = ::testing::internal::GetCapturedStderr();
      EXPECT_EQ(noise, "") << cut;
      ASSERT_FALSE(message.empty()) << cut << " was read";
      EXPECT_NE(message.find(cut.string()), std::string::npos) << message;
      if (keep >= 9) {  // past the signature: the structure check speaks
        EXPECT_NE(message.find("truncated or corrupt"), std::string::npos) << message;
        EXPECT_NE(message.find("regenerate or re-download"), std::string::npos) << message;
      }
      ++cases;
    }
    // The whole file still reads, and through read_image_file too.
    EXPECT_FALSE(read_image_file(tmp / name, "test image").empty()) << name;
  }
  EXPECT_EQ(cases, 18u);
  // A byte changed inside the compressed pixels: the chunk's CRC says so, libpng is not asked.
  std::string flipped = read_file_bytes(tmp / "d.png", "test");
  const size_t idat = flipped.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  flipped[idat + 10] = static_cast<char>(flipped[idat + 10] ^ 0x5a);
  write_bytes_atomically(tmp / "flipped.png", flipped);
  ::testing::internal::CaptureStderr();
  try {
    read_depth_png(tmp / "flipped.png", kUnit);
    ADD_FAILURE() << "a changed PNG was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("chunk IDAT at byte"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fails its CRC check"), std::string::npos) << e.what();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  // A disparity map (read_image_file) cut short: the same error.
  write_bytes_atomically(tmp / "disp.png", read_file_bytes(tmp / "g.png", "test").substr(0, 60));
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(read_image_file(tmp / "disp.png", "disparity image"), Error);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// Nothing crashes: truncated and randomly changed PNG / BMP files read or give a binfuse::Error.
TEST(DepthPng, TruncatedAndMutatedFilesNeverCrash) {
  test::TempDir tmp;
  write_random_images(tmp, 16, 24);
  cv::RNG rng(5);
  size_t errors = 0;
  for (const char* name : {"d.png", "g.bmp", "g.png"}) {
    const std::string original = read_file_bytes(tmp / name, "test");
    const bool depth = name[0] == 'd';
    const auto attempt = [&](const std::string& bytes) {
      write_bytes_atomically(tmp / (std::string("fuzz_") + name), bytes);
      try {
        if (depth) read_depth_png(tmp / (std::string("fuzz_") + name), kUnit);
        else read_gray_image(tmp / (std::string("fuzz_") + name));
      } catch (const Error&) {
        ++errors;
      }
    };
    for (size_t n = 0; n < original.size(); n += 7) attempt(original.substr(0, n));
    for (int k = 0; k < 100; ++k) {
      std::string bytes = original;
      // Headers are where decoders go wrong: mutate the first 64 bytes mostly.
      const int span = k % 2 == 0 ? std::min<int>(64, static_cast<int>(bytes.size()))
                                  : static_cast<int>(bytes.size());
      bytes[static_cast<size_t>(rng.uniform(0, span))] = static_cast<char>(rng.uniform(0, 256));
      attempt(bytes);
    }
  }
  EXPECT_GT(errors, 50u);
}

TEST(GrayImage, BmpAndPngRoundTripsAreBitExact) {
  test::TempDir tmp;
  GrayImage g(31, 45);
  cv::randu(g, 0, 256);
  for (const char* name : {"g.bmp", "g.png"}) {
    write_gray_image(tmp / name, g);
    const GrayImage back = read_gray_image(tmp / name);
    ASSERT_EQ(back.size(), g.size()) << name;
    EXPECT_EQ(cv::norm(g, back, cv::NORM_INF), 0.0) << name;
  }
  // Independent check: the BMP is an 8-bit file OpenCV reads as one channel.
  EXPECT_EQ(cv::imread((tmp / "g.bmp").string(), cv::IMREAD_UNCHANGED).type(), CV_8UC1);
  EXPECT_THROW(write_gray_image(tmp / "g.jpg", g), Error);
  EXPECT_TRUE(!fs::exists(tmp / "g.jpg"));
}

TEST(GrayImage, ColourIsConvertedToGrey) {
  test::TempDir tmp;
  cv::Mat colour(2, 2, CV_8UC3, cv::Scalar(0, 0, 255));  // pure red (BGR)
  cv::imwrite((tmp / "red.png").string(), colour);
  const GrayImage g = read_gray_image(tmp / "red.png");
  ASSERT_EQ(g.size(), cv::Size(2, 2));
  EXPECT_EQ(g(0, 0), 76);  // ITU-R BT.601: 0.299 * 255 = 76.2
}

TEST(GrayImage, ThreeEqualChannelsAreGreyAsIs) {
  test::TempDir tmp;
  GrayImage g(5, 7);
  cv::randu(g, 0, 256);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{g, g, g}, bgr);
  cv::imwrite((tmp / "grey24.bmp").string(), bgr);
  ASSERT_EQ(cv::imread((tmp / "grey24.bmp").string(), cv::IMREAD_UNCHANGED).channels(), 3);
  EXPECT_EQ(cv::norm(read_gray_image(tmp / "grey24.bmp"), g, cv::NORM_INF), 0.0);
}

TEST(GrayImage, BadFilesAreErrors) {
  test::TempDir tmp;
  EXPECT_THROW(read_gray_image(tmp / "missing.bmp"), Error);
  std::ofstream(tmp / "garbage.bmp") << "BM garbage after a plausible signature";
  expect_error_naming([&] { read_gray_image(tmp / "garbage.bmp"); }, "garbage.bmp");
  cv::imwrite((tmp / "sixteen.png").string(), cv::Mat(4, 4, CV_16UC1, cv::Scalar(700)));
  expect_error_naming([&] { read_gray_image(tmp / "sixteen.png"); }, "sixteen.png");
}

}  // namespace
}  // namespace binfuse::io
