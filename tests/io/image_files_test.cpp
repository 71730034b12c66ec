// The confidence's image files: a float TIFF keeps NaN and every value bit for bit, a 16-bit PNG
// depth is value x unit, a float TIFF depth is read as mm, and wrong kinds are refused.
#include "binfuse/io/image_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/depth_png.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(ImageFiles, FloatTiffRoundTripKeepsNanAndValues) {
  test::TempDir dir;
  FloatImage image(2, 3, 0.0f);
  image(0, 0) = 1.25f;
  image(0, 1) = std::numeric_limits<float>::quiet_NaN();
  image(1, 2) = -3.0e-7f;
  write_float_tiff(dir / "m.tiff", image);
  const DepthImage back = read_depth_any(dir / "m.tiff", 1.0);
  ASSERT_EQ(back.rows, 2);
  ASSERT_EQ(back.cols, 3);
  EXPECT_EQ(back(0, 0), 1.25f);
  EXPECT_TRUE(std::isnan(back(0, 1)));
  EXPECT_EQ(back(1, 2), -3.0e-7f);
  EXPECT_EQ(back(1, 0), 0.0f);
  EXPECT_THROW(write_float_tiff(dir / "m.png", image), Error);
}

TEST(ImageFiles, PngDepthIsValueTimesUnitAndDisparityIsAsStored) {
  test::TempDir dir;
  cv::Mat_<uint16_t> raw(1, 2);
  raw(0, 0) = 0;
  raw(0, 1) = 16000;
  ASSERT_TRUE(cv::imwrite((dir / "d.png").string(), raw));
  const DepthImage depth = read_depth_any(dir / "d.png", 0.03125);
  EXPECT_EQ(depth(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(depth(0, 1), 500.0f);  // 16000 x 0.03125 mm
  const cv::Mat disparity = read_disparity(dir / "d.png");
  EXPECT_EQ(disparity.type(), CV_16UC1);
  EXPECT_EQ(disparity.at<uint16_t>(0, 1), 16000);
}

TEST(ImageFiles, WrongKindsAreRefused) {
  test::TempDir dir;
  const cv::Mat colour(2, 2, CV_8UC3, cv::Scalar(1, 2, 3));
  write_png(dir / "c.png", colour);
  EXPECT_EQ(cv::imread((dir / "c.png").string(), cv::IMREAD_UNCHANGED).channels(), 3);
  EXPECT_THROW(read_disparity(dir / "c.png"), Error);          // a colour picture
  EXPECT_THROW(write_png(dir / "c.tiff", colour), Error);      // not .png
  const cv::Mat_<uint8_t> grey(2, 2, uint8_t{7});
  ASSERT_TRUE(cv::imwrite((dir / "g.tiff").string(), grey));
  EXPECT_THROW(read_depth_any(dir / "g.tiff", 1.0), Error);    // 8-bit TIFF is no depth in mm
  EXPECT_THROW(read_depth_any(dir / "none.tiff", 1.0), Error);
}

// A float TIFF as other tools write it: the directory (IFD) right after the header, then the strip
// arrays, then uncompressed strips of `rows_per_strip` rows; in the byte order "II" or "MM", classic
// (42: 4-byte offsets, 12-byte entries) or BigTIFF (43: 8-byte offsets and counts, 20-byte entries,
// the strip arrays as LONG8), written by hand from the TIFF 6.0 and BigTIFF layouts.
std::string float_tiff_directory_first(const FloatImage& image, int rows_per_strip, bool big_endian,
                                       bool bigtiff = false) {
  std::string b;
  const auto put = [&](uint64_t v, int bytes) {
    for (int k = 0; k < bytes; ++k) {
      const int shift = 8 * (big_endian ? bytes - 1 - k : k);
      b.push_back(static_cast<char>(v >> shift & 0xff));
    }
  };
  const int word = bigtiff ? 8 : 4;  // offsets, counts, the value field of an entry
  const auto width = static_cast<uint32_t>(image.cols), height = static_cast<uint32_t>(image.rows);
  const auto strips = (height + static_cast<uint32_t>(rows_per_strip) - 1) / static_cast<uint32_t>(rows_per_strip);
  const uint32_t entries = 11;
  const uint32_t header = bigtiff ? 16 : 8, count_bytes = bigtiff ? 8 : 2, entry_bytes = bigtiff ? 20 : 12;
  const uint32_t arrays = header + count_bytes + entries * entry_bytes + static_cast<uint32_t>(word);
  const uint32_t data = arrays + 2 * static_cast<uint32_t>(word) * strips;
  b += big_endian ? "MM" : "II";
  if (bigtiff) {
    put(43, 2);
    put(8, 2);  // the size of an offset
    put(0, 2);
    put(header, 8);
  } else {
    put(42, 2);
    put(header, 4);
  }
  put(entries, static_cast<int>(count_bytes));
  const auto entry = [&](uint32_t tag, uint32_t type, uint32_t count, uint64_t value) {
    put(tag, 2);
    put(type, 2);
    put(count, word);
    const int size = type == 3 && count == 1 ? 2 : type == 4 && count == 1 ? 4 : word;
    put(value, size);  // a value shorter than the field sits in its first bytes
    put(0, word - size);
  };
  const uint32_t array_type = bigtiff ? 16 : 4;  // LONG8 or LONG
  entry(256, 3, 1, width);                 // ImageWidth
  entry(257, 3, 1, height);                // ImageLength
  entry(258, 3, 1, 32);                    // BitsPerSample
  entry(259, 3, 1, 1);                     // Compression: none
  entry(262, 3, 1, 1);                     // PhotometricInterpretation: black is zero
  entry(273, array_type, strips, arrays);  // StripOffsets
  entry(277, 3, 1, 1);                     // SamplesPerPixel
  entry(278, 3, 1, static_cast<uint32_t>(rows_per_strip));  // RowsPerStrip
  entry(279, array_type, strips, arrays + static_cast<uint32_t>(word) * strips);  // StripByteCounts
  entry(284, 3, 1, 1);                     // PlanarConfiguration: contiguous
  entry(339, 3, 1, 3);                     // SampleFormat: IEEE float
  put(0, word);                            // no next directory
  for (uint32_t s = 0; s < strips; ++s) put(data + s * static_cast<uint32_t>(rows_per_strip) * width * 4, word);
  for (uint32_t s = 0; s < strips; ++s)
    put(std::min<uint32_t>(static_cast<uint32_t>(rows_per_strip), height - s * static_cast<uint32_t>(rows_per_strip)) *
            width * 4,
        word);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      uint32_t bits = 0;
      std::memcpy(&bits, &image(r, c), 4);
      put(bits, 4);
    }
  return b;
}

// `back` holds `image` bit for bit (NaN where it is NaN).
void expect_same_float_map(const cv::Mat& back, const FloatImage& image, const std::string& name) {
  ASSERT_EQ(back.type(), CV_32FC1) << name;
  ASSERT_EQ(back.size(), image.size()) << name;
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      if (std::isnan(image(r, c))) EXPECT_TRUE(std::isnan(back.at<float>(r, c))) << name;
      else EXPECT_EQ(back.at<float>(r, c), image(r, c)) << name << " (" << r << ", " << c << ")";
    }
}

// A float TIFF cut short (a truncated download) or whose strips run past the end of the file is
// refused by its structure before OpenCV / libtiff see it (docs/reliability.md, F13): a
// binfuse::Error naming the file that says to regenerate it, and nothing on stderr before it (OpenCV
// printed "[ WARN:0@…] … TIFFReadEncodedStrip …" and "imdecode_(''): can't read data: …" for a
// file whose directory came first). The whole files still read back equal.
TEST(ImageFiles, TruncatedFloatTiffsAreRefusedNamingTheFileWithNothingPrintedBefore) {
  test::TempDir dir;
  FloatImage image(20, 30);
  cv::randu(image, -500.0f, 2000.0f);
  image(3, 4) = std::numeric_limits<float>::quiet_NaN();
  write_float_tiff(dir / "opencv.tiff", image);  // libtiff (as OpenCV) writes the pixels first, the directory last
  write_bytes_atomically(dir / "first_ii.tif", float_tiff_directory_first(image, 4, false));
  write_bytes_atomically(dir / "first_mm.tif", float_tiff_directory_first(image, 4, true));
  size_t cases = 0;
  for (const char* name : {"opencv.tiff", "first_ii.tif", "first_mm.tif"}) {
    const std::string whole = read_file_bytes(dir / name, "test");
    expect_same_float_map(read_depth_any(dir / name, 1.0), image, name);
    expect_same_float_map(read_disparity(dir / name), image, name);
    // Inside the header, inside the directory, 300 bytes (the directory whole, the strips not:
    // they run past the end), half, and one byte short.
    for (const size_t keep : {size_t{6}, size_t{40}, size_t{300}, whole.size() / 2, whole.size() - 1}) {
      const std::filesystem::path cut = dir / ("cut_" + std::to_string(keep) + "_" + name);
      write_bytes_atomically(cut, whole.substr(0, keep));
      for (const bool depth : {true, false}) {
        ::testing::internal::CaptureStderr();
        std::string where, message;
        try {
          if (depth) read_depth_any(cut, 1.0);
          else read_disparity(cut);
        } catch (const Error& e) {
          where = e.where();
          message = e.what();
        }
        EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << cut;
        ASSERT_FALSE(message.empty()) << cut << " was read";
        EXPECT_EQ(where, cut.string()) << message;
        EXPECT_NE(message.find(depth ? "depth image is truncated or corrupt" : "disparity image is truncated or corrupt"),
                  std::string::npos)
            << message;
        EXPECT_NE(message.find("regenerate"), std::string::npos) << message;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 30u);
  // The directory whole, a strip's byte count past the end: named as that strip.
  std::string long_strip = read_file_bytes(dir / "first_ii.tif", "test");
  const size_t counts = 8 + 2 + 11 * 12 + 4 + 4 * 5;  // 5 strips of 4 rows
  long_strip[counts + 4 * 4 + 2] = '\x7f';             // the last strip's count: about 8 MB
  write_bytes_atomically(dir / "long_strip.tif", long_strip);
  ::testing::internal::CaptureStderr();
  try {
    read_depth_any(dir / "long_strip.tif", 1.0);
    ADD_FAILURE() << "a strip past the end was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("strip 4 of 5 needs"), std::string::npos) << e.what();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// A BigTIFF float map (8-byte offsets, as libtiff writes files over 4 GB, or when asked) reads
// back bit for bit in both byte orders; one cut short anywhere, or with a header that announces
// offsets of 4 bytes, is refused naming the file, with nothing printed before the error.
TEST(ImageFiles, BigTiffFloatMapsReadBackAndTruncatedOnesAreRefused) {
  test::TempDir dir;
  FloatImage image(20, 30);
  cv::randu(image, -500.0f, 2000.0f);
  image(7, 2) = std::numeric_limits<float>::quiet_NaN();
  size_t refused = 0;
  for (const bool big_endian : {false, true}) {
    const std::string name = big_endian ? "big_mm.tif" : "big_ii.tif";
    const std::string whole = float_tiff_directory_first(image, 4, big_endian, true);
    ASSERT_EQ(whole.substr(0, 4), big_endian ? std::string("MM\0+", 4) : std::string("II+\0", 4));
    write_bytes_atomically(dir / name, whole);
    ASSERT_NO_FATAL_FAILURE(expect_same_float_map(read_depth_any(dir / name, 1.0), image, name));
    std::string four_byte_offsets = whole;
    four_byte_offsets[big_endian ? 5 : 4] = 4;
    // Inside the 16-byte header, inside the directory (8 + 11 x 20 bytes), inside the strip arrays,
    // half, one byte short; then the header that says offsets are 4 bytes.
    std::vector<std::pair<std::string, std::string>> bad;
    for (const size_t keep : {size_t{10}, size_t{120}, size_t{260}, whole.size() / 2, whole.size() - 1})
      bad.emplace_back("cut_" + std::to_string(keep) + "_" + name, whole.substr(0, keep));
    bad.emplace_back("word4_" + name, four_byte_offsets);
    for (const auto& [file, bytes] : bad) {
      write_bytes_atomically(dir / file, bytes);
      ::testing::internal::CaptureStderr();
      std::string where, message;
      try {
        read_depth_any(dir / file, 1.0);
      } catch (const Error& e) {
        where = e.where();
        message = e.what();
      }
      EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << file;
      ASSERT_FALSE(message.empty()) << file << " was read";
      EXPECT_EQ(where, (dir / file).string()) << message;
      EXPECT_NE(message.find("depth image is truncated or corrupt"), std::string::npos) << message;
      if (file.rfind("word4_", 0) == 0) {
        EXPECT_NE(message.find("BigTIFF header is invalid"), std::string::npos) << message;
      }
      ++refused;
    }
  }
  EXPECT_EQ(refused, 12u);
}

}  // namespace
}  // namespace binfuse::io
