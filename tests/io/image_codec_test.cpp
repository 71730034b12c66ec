// The PNG / BMP / TIFF codecs against OpenCV's imgcodecs as the peer: what one writes the other
// reads back pixel for pixel, and files written by hand (palettes, bit fields, low bit depths,
// top-down rows) decode as cv::imdecode(IMREAD_UNCHANGED) decodes them.
#include "binfuse/io/image_codec.h"

#include <gtest/gtest.h>
#include <png.h>
#include <tiffio.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

cv::Mat random_image(int rows, int cols, int type, uint64_t seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  const double high = CV_MAT_DEPTH(type) == CV_8U ? 256 : CV_MAT_DEPTH(type) == CV_16U ? 65536 : 1000.0;
  rng.fill(m, cv::RNG::UNIFORM, 0, high);
  return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  cv::Mat diff;
  cv::compare(a.reshape(1), b.reshape(1), diff, cv::CMP_NE);
  return cv::countNonZero(diff) == 0;
}

std::string as_string(const std::vector<uint8_t>& v) { return {v.begin(), v.end()}; }

cv::Mat opencv_decode(const std::string& bytes) {
  const std::vector<uint8_t> v(bytes.begin(), bytes.end());
  return cv::imdecode(v, cv::IMREAD_UNCHANGED);
}

std::string opencv_encode(const cv::Mat& image, const std::string& extension) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(extension, image, bytes)) << extension;
  return as_string(bytes);
}

const std::vector<int> kPngTypes = {CV_8UC1, CV_16UC1, CV_8UC3, CV_8UC4, CV_16UC3, CV_16UC4};

TEST(ImageCodec, PngRoundTripsWithOpenCvBothWays) {
  for (const int type : kPngTypes) {
    const cv::Mat image = random_image(37, 53, type, 11 + static_cast<uint64_t>(type));
    const DecodedImage ours = decode_png(opencv_encode(image, ".png"));
    EXPECT_TRUE(ours.problem.empty()) << ours.problem;
    EXPECT_TRUE(same(ours.image, image)) << "OpenCV -> binfuse, type " << type;
    const std::string mine = as_string(encode_png(image, "test"));
    EXPECT_TRUE(same(opencv_decode(mine), image)) << "binfuse -> OpenCV, type " << type;
    // OpenCV's settings (sub filter, level 1, run-length strategy): the same bytes, so simulated
    // data sets are the files they were.
    EXPECT_EQ(mine, opencv_encode(image, ".png")) << type;
  }
}

// A PNG assembled by hand: IHDR, optional PLTE and tRNS, one IDAT of rows with filter 0, IEND.
// `raw_idat` replaces the compressed rows (broken deflate data under a right CRC).
std::string png_by_hand(uint32_t width, uint32_t height, int bit_depth, int colour, const std::vector<uint8_t>& rows,
                        const std::vector<uint8_t>& palette = {}, const std::vector<uint8_t>& transparency = {},
                        const std::string& raw_idat = "") {
  std::string out("\x89PNG\r\n\x1a\n", 8);
  const auto be32 = [](std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>(v >> (8 * k)));
  };
  const auto chunk = [&](const std::string& type, const std::string& data) {
    be32(out, static_cast<uint32_t>(data.size()));
    const std::string body = type + data;
    out += body;
    be32(out, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
  };
  std::string ihdr;
  be32(ihdr, width);
  be32(ihdr, height);
  ihdr += {static_cast<char>(bit_depth), static_cast<char>(colour), 0, 0, 0};
  chunk("IHDR", ihdr);
  if (!palette.empty()) chunk("PLTE", std::string(palette.begin(), palette.end()));
  if (!transparency.empty()) chunk("tRNS", std::string(transparency.begin(), transparency.end()));
  uLongf size = compressBound(static_cast<uLong>(rows.size()));
  std::string z(size, '\0');
  EXPECT_EQ(compress(reinterpret_cast<Bytef*>(z.data()), &size, rows.data(), static_cast<uLong>(rows.size())), Z_OK);
  z.resize(size);
  chunk("IDAT", raw_idat.empty() ? z : raw_idat);
  chunk("IEND", "");
  return out;
}

// An Adam7-interlaced 8-bit RGB PNG of 13 x 11 random pixels, written with libpng.
std::string interlaced_png() {
  const cv::Mat image = random_image(11, 13, CV_8UC3, 21);
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(
      png, &out, [](png_structp p, png_bytep d, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(d), n);
      },
      nullptr);
  png_set_IHDR(png, info, 13, 11, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_interlace_handling(png);
  std::vector<png_bytep> rows;
  for (int r = 0; r < image.rows; ++r) rows.push_back(const_cast<png_bytep>(image.ptr<png_byte>(r)));
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

TEST(ImageCodec, HandMadePngsDecodeAsOpenCvDecodesThem) {
  struct Case {
    const char* name;
    std::string bytes;
  };
  // 4 x 2 pixels; every row starts with filter type 0.
  const std::vector<Case> cases = {
      {"grey 1 bit", png_by_hand(4, 2, 1, 0, {0, 0b10100000, 0, 0b01010000})},
      {"grey 4 bit", png_by_hand(4, 2, 4, 0, {0, 0x01, 0x2f, 0, 0xa5, 0x3c})},
      {"grey + alpha 8 bit", png_by_hand(4, 2, 8, 4, {0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 9, 10, 11, 12, 13, 14, 15, 16})},
      {"grey + alpha 16 bit",
       png_by_hand(2, 1, 16, 4, {0, 0x12, 0x34, 0xff, 0x00, 0xab, 0xcd, 0x00, 0x01})},
      {"palette 8 bit", png_by_hand(4, 2, 8, 3, {0, 0, 1, 2, 1, 0, 2, 2, 0, 1}, {10, 20, 30, 40, 50, 60, 70, 80, 90})},
      {"palette 2 bit + tRNS",
       png_by_hand(4, 2, 2, 3, {0, 0b00011011, 0, 0b11100100}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 250, 251, 252}, {0, 128})},
      {"RGB + tRNS", png_by_hand(2, 1, 8, 2, {0, 1, 2, 3, 9, 9, 9}, {}, {0, 9, 0, 9, 0, 9})},
      {"grey + tRNS", png_by_hand(3, 1, 8, 0, {0, 5, 9, 200}, {}, {0, 9})},
      {"RGB 16 bit + tRNS", png_by_hand(1, 2, 16, 2, {0, 1, 2, 3, 4, 5, 6, 0, 0, 9, 0, 9, 0, 9}, {}, {0, 9, 0, 9, 0, 9})},
      {"interlaced (Adam7)", interlaced_png()},
  };
  for (const Case& c : cases) {
    const cv::Mat peer = opencv_decode(c.bytes);
    ASSERT_FALSE(peer.empty()) << c.name;
    const DecodedImage ours = decode_png(c.bytes);
    EXPECT_TRUE(ours.problem.empty()) << c.name << ": " << ours.problem;
    EXPECT_TRUE(same(ours.image, peer)) << c.name << ": type " << ours.image.type() << " vs OpenCV " << peer.type();
  }
}

TEST(ImageCodec, BrokenPngIsAProblemNotACrash) {
  const std::string good = opencv_encode(random_image(64, 64, CV_8UC1, 3), ".png");
  testing::internal::CaptureStderr();
  for (const size_t keep : {size_t{8}, size_t{30}, good.size() / 2, good.size() - 13}) {
    const DecodedImage d = decode_png(good.substr(0, keep));
    EXPECT_TRUE(d.image.empty()) << keep;
    EXPECT_FALSE(d.problem.empty()) << keep;
  }
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x5a);  // inside the IDAT data
  EXPECT_FALSE(decode_png(flipped).problem.empty());
  // Deflate data that is not deflate, under a right CRC: zlib's error, not libpng's CRC check.
  const DecodedImage broken = decode_png(png_by_hand(4, 2, 8, 0, {0, 1, 2, 3, 4, 0, 5, 6, 7, 8}, {}, {}, "not deflate data"));
  EXPECT_TRUE(broken.image.empty());
  EXPECT_FALSE(broken.problem.empty());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "a decoder printed something";
  EXPECT_THROW(encode_png(cv::Mat(4, 4, CV_32FC1), "out.png"), Error);
  EXPECT_THROW(encode_png(cv::Mat(4, 4, CV_8UC2), "out.png"), Error);
}

// A wrong CRC on intact IDAT data: refused, unless the caller has checked the CRCs itself
// (read_image_file's structure check), when libpng does not compute them again.
TEST(ImageCodec, CrcsCheckedByTheCallerAreNotComputedAgain) {
  const cv::Mat image = random_image(16, 16, CV_16UC1, 4);
  std::string bytes = opencv_encode(image, ".png");
  ASSERT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
  const size_t idat_crc = bytes.size() - 16;  // the 4 bytes before IEND's 12
  bytes[idat_crc] = static_cast<char>(bytes[idat_crc] ^ 0x01);
  EXPECT_NE(decode_png(bytes).problem.find("CRC"), std::string::npos) << decode_png(bytes).problem;
  const DecodedImage trusted = decode_png(bytes, /*crcs_checked=*/true);
  EXPECT_TRUE(trusted.problem.empty()) << trusted.problem;
  EXPECT_TRUE(same(trusted.image, image));
}

TEST(ImageCodec, BmpRoundTripsWithOpenCvBothWays) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    for (const int cols : {53, 56}) {  // padded rows and unpadded ones
      const cv::Mat image = random_image(31, cols, type, 5 + static_cast<uint64_t>(cols));
      const DecodedImage ours = decode_bmp(opencv_encode(image, ".bmp"));
      EXPECT_TRUE(ours.problem.empty()) << ours.problem;
      EXPECT_TRUE(same(ours.image, image)) << "OpenCV -> binfuse, type " << type << ", " << cols << " columns";
      const std::string mine = as_string(encode_bmp(image, "test"));
      EXPECT_TRUE(same(opencv_decode(mine), image)) << "binfuse -> OpenCV, type " << type;
      // The same header fields as OpenCV's writer: the same bytes.
      EXPECT_EQ(mine, opencv_encode(image, ".bmp")) << type;
    }
  }
  EXPECT_THROW(encode_bmp(cv::Mat(4, 4, CV_16UC1), "out.bmp"), Error);
}

// A BMP assembled by hand with a 40-byte (or 12-byte core) header.
std::string bmp_by_hand(int32_t width, int32_t height, uint16_t bits, uint32_t compression,
                        const std::vector<uint8_t>& palette_bgrx, const std::vector<uint8_t>& masks,
                        const std::vector<uint8_t>& pixels, bool core = false) {
  std::string out = "BM";
  const auto le = [](std::string& s, uint32_t v, int n) {
    for (int k = 0; k < n; ++k) s.push_back(static_cast<char>(v >> (8 * k)));
  };
  const uint32_t header = core ? 12 : 40;
  const auto offset = static_cast<uint32_t>(14 + header + masks.size() + palette_bgrx.size());
  le(out, offset + static_cast<uint32_t>(pixels.size()), 4);
  le(out, 0, 4);
  le(out, offset, 4);
  le(out, header, 4);
  if (core) {
    le(out, static_cast<uint32_t>(width), 2), le(out, static_cast<uint32_t>(height), 2), le(out, 1, 2), le(out, bits, 2);
  } else {
    le(out, static_cast<uint32_t>(width), 4), le(out, static_cast<uint32_t>(height), 4), le(out, 1, 2), le(out, bits, 2);
    le(out, compression, 4);
    for (int k = 0; k < 5; ++k) le(out, 0, 4);
  }
  out += std::string(masks.begin(), masks.end());
  out += std::string(palette_bgrx.begin(), palette_bgrx.end());
  out += std::string(pixels.begin(), pixels.end());
  return out;
}

std::vector<uint8_t> grey_palette(int entries) {
  std::vector<uint8_t> p;
  for (int k = 0; k < entries; ++k) {
    const auto v = static_cast<uint8_t>(255 * k / (entries - 1));
    p.insert(p.end(), {v, v, v, 0});
  }
  return p;
}

TEST(ImageCodec, HandMadeBmpsDecodeAsOpenCvDecodesThem) {
  struct Case {
    const char* name;
    std::string bytes;
  };
  // A 4-bit palette without biClrUsed has 16 entries (blue, green, red, 0).
  std::vector<uint8_t> colours;
  for (int k = 0; k < 16; ++k)
    colours.insert(colours.end(), {static_cast<uint8_t>(10 * k), static_cast<uint8_t>(255 - 7 * k),
                                   static_cast<uint8_t>(3 * k + 1), 0});
  // 256 grey entries of 3 bytes (a colour one OpenCV 4.6 turns grey in a core-header file: its
  // reader sets the colour flag only for 40-byte headers; binfuse keeps the colour).
  std::vector<uint8_t> core_palette;
  for (int k = 0; k < 3 * 256; ++k) core_palette.push_back(static_cast<uint8_t>(255 - k / 3));
  const std::vector<Case> cases = {
      // 5 x 2, 1 bit, rows padded to 4 bytes
      {"1 bit grey palette", bmp_by_hand(5, 2, 1, 0, grey_palette(2), {}, {0b10110000, 0, 0, 0, 0b01001000, 0, 0, 0})},
      {"4 bit colour palette", bmp_by_hand(3, 2, 4, 0, colours, {}, {0x01, 0x20, 0, 0, 0x33, 0x10, 0, 0})},
      {"8 bit grey palette, top-down", bmp_by_hand(3, -2, 8, 0, grey_palette(256), {}, {0, 128, 255, 0, 7, 8, 9, 0})},
      {"8 bit core header", bmp_by_hand(2, 2, 8, 0, core_palette, {}, {0, 2, 0, 0, 1, 255, 0, 0}, true)},
      {"16 bit 5-5-5", bmp_by_hand(2, 1, 16, 0, {}, {}, {0xff, 0x7f, 0x1f, 0x42})},
      {"16 bit 5-6-5 bit fields",
       bmp_by_hand(2, 1, 16, 3, {}, {0x00, 0xf8, 0, 0, 0xe0, 0x07, 0, 0, 0x1f, 0, 0, 0}, {0xff, 0xff, 0x1f, 0x08})},
      {"24 bit top-down", bmp_by_hand(2, -2, 24, 0, {}, {}, {1, 2, 3, 4, 5, 6, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0})},
      {"32 bit", bmp_by_hand(2, 1, 32, 0, {}, {}, {1, 2, 3, 4, 5, 6, 7, 8})},
      {"32 bit bit fields",
       bmp_by_hand(2, 1, 32, 3, {}, {0, 0, 0xff, 0, 0, 0xff, 0, 0, 0xff, 0, 0, 0}, {1, 2, 3, 4, 5, 6, 7, 8})},
  };
  for (const Case& c : cases) {
    const cv::Mat peer = opencv_decode(c.bytes);
    ASSERT_FALSE(peer.empty()) << c.name;
    const DecodedImage ours = decode_bmp(c.bytes);
    EXPECT_TRUE(ours.problem.empty()) << c.name << ": " << ours.problem;
    EXPECT_TRUE(same(ours.image, peer)) << c.name << ": type " << ours.image.type() << " vs OpenCV " << peer.type()
                                        << "\nours\n" << ours.image << "\nOpenCV\n" << peer;
  }
}

TEST(ImageCodec, UnsupportedOrBrokenBmpIsAProblem) {
  const std::string rle = bmp_by_hand(2, 1, 8, 1, grey_palette(256), {}, {2, 7, 0, 1});
  EXPECT_NE(decode_bmp(rle).problem.find("run-length"), std::string::npos) << decode_bmp(rle).problem;
  const std::string good = bmp_by_hand(3, 2, 8, 0, grey_palette(256), {}, {0, 128, 255, 0, 7, 8, 9, 0});
  EXPECT_FALSE(decode_bmp(good.substr(0, good.size() - 1)).problem.empty());
  // A pixel naming a palette entry the file does not have.
  std::string short_palette = bmp_by_hand(2, 1, 8, 0, {1, 1, 1, 0, 2, 2, 2, 0}, {}, {0, 5, 0, 0});
  short_palette[46] = 2;  // biClrUsed = 2
  EXPECT_NE(decode_bmp(short_palette).problem.find("palette"), std::string::npos) << decode_bmp(short_palette).problem;
}

TEST(ImageCodec, TiffRoundTripsWithOpenCvBothWays) {
  for (const int type : {CV_32FC1, CV_16UC1, CV_8UC1, CV_8UC3, CV_16UC3, CV_32FC3}) {
    const cv::Mat image = random_image(29, 41, type, 7 + static_cast<uint64_t>(type));
    const std::string mine = as_string(encode_tiff(image, "test"));
    EXPECT_TRUE(same(opencv_decode(mine), image)) << "binfuse -> OpenCV, type " << type;
    EXPECT_TRUE(same(decode_tiff(mine).image, image)) << "binfuse -> binfuse, type " << type;
    // OpenCV writes three float channels as LogLuv (photometric 32845), which binfuse refuses by name.
    const DecodedImage ours = decode_tiff(opencv_encode(image, ".tiff"));
    if (type == CV_32FC3) {
      EXPECT_NE(ours.problem.find("photometric interpretation 32845"), std::string::npos) << ours.problem;
      continue;
    }
    EXPECT_TRUE(ours.problem.empty()) << ours.problem;
    EXPECT_TRUE(same(ours.image, image)) << "OpenCV -> binfuse, type " << type;
  }
  // Four channels: OpenCV's BGRA TIFF is read as it holds it.
  const cv::Mat bgra = random_image(9, 11, CV_8UC4, 2);
  EXPECT_TRUE(same(decode_tiff(opencv_encode(bgra, ".tiff")).image, bgra));
  EXPECT_THROW(encode_tiff(bgra, "out.tiff"), Error);
  EXPECT_THROW(encode_tiff(cv::Mat(4, 4, CV_64FC1), "out.tiff"), Error);
}

// A tiled TIFF (16 x 16 tiles) written with libtiff, through a file: partial tiles at the right and
// bottom edges unless the size is a multiple of 16. tile_w / tile_h override the tile size tag.
std::string tiled_tiff(const cv::Mat& image, uint32_t tile_w = 16, uint32_t tile_h = 16) {
  test::TempDir dir;
  const std::string path = (dir.path() / "tiled.tif").string();
  TIFF* tif = TIFFOpen(path.c_str(), "w");
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(image.cols));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(image.rows));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(image.channels()));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(8 * image.elemSize1()));
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, image.depth() == CV_32F ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, image.channels() == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
  TIFFSetField(tif, TIFFTAG_TILEWIDTH, tile_w);
  TIFFSetField(tif, TIFFTAG_TILELENGTH, tile_h);
  const size_t pixel = image.elemSize();
  std::vector<uint8_t> tile(size_t{tile_w} * tile_h * pixel);
  for (uint32_t y = 0; y < static_cast<uint32_t>(image.rows); y += tile_h)
    for (uint32_t x = 0; x < static_cast<uint32_t>(image.cols); x += tile_w) {
      std::fill(tile.begin(), tile.end(), uint8_t{0});
      for (uint32_t r = 0; r < tile_h && y + r < static_cast<uint32_t>(image.rows); ++r)
        for (uint32_t c = 0; c < tile_w && x + c < static_cast<uint32_t>(image.cols); ++c) {
          const uint8_t* src = image.ptr<uint8_t>(static_cast<int>(y + r)) + (x + c) * pixel;
          uint8_t* dst = tile.data() + (size_t{r} * tile_w + c) * pixel;
          std::copy(src, src + pixel, dst);
          if (image.channels() == 3) std::swap_ranges(dst, dst + image.elemSize1(), dst + 2 * image.elemSize1());  // BGR -> RGB
        }
      TIFFWriteTile(tif, tile.data(), x, y, 0, 0);
    }
  TIFFClose(tif);
  return read_file_bytes(path, "tiled TIFF");
}

TEST(ImageCodec, TiledTiffsDecodeAsOpenCvDecodesThem) {
  for (const int type : {CV_32FC1, CV_16UC1, CV_8UC3}) {
    for (const cv::Size size : {cv::Size(41, 29), cv::Size(32, 16)}) {
      const cv::Mat image = random_image(size.height, size.width, type, 31 + static_cast<uint64_t>(type));
      const std::string bytes = tiled_tiff(image);
      const DecodedImage ours = decode_tiff(bytes);
      EXPECT_TRUE(ours.problem.empty()) << ours.problem;
      EXPECT_TRUE(same(ours.image, image)) << "type " << type << ", " << size;
      EXPECT_TRUE(same(ours.image, opencv_decode(bytes))) << "type " << type << ", " << size;
    }
  }
  // A tile far larger than the image is refused before its buffer is made.
  const std::string huge = tiled_tiff(random_image(1, 1, CV_8UC1, 1), 1u << 12, 1u << 12);
  EXPECT_NE(decode_tiff(huge).problem.find("tile size"), std::string::npos) << decode_tiff(huge).problem;
}

TEST(ImageCodec, BrokenTiffIsAProblemNotACrash) {
  const std::string good = as_string(encode_tiff(random_image(64, 64, CV_32FC1, 9), "test"));
  testing::internal::CaptureStderr();
  for (const size_t keep : {size_t{8}, size_t{100}, good.size() / 2, good.size() - 20}) {
    const DecodedImage d = decode_tiff(good.substr(0, keep));
    EXPECT_TRUE(d.image.empty()) << keep;
    EXPECT_FALSE(d.problem.empty()) << keep;
  }
  EXPECT_FALSE(decode_tiff(std::string("II*\0\x08\0\0\0garbage", 15)).problem.empty());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "a decoder printed something";
}

}  // namespace
}  // namespace binfuse::io
