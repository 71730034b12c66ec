#include "binfuse/io/depth_png.h"

#include <spdlog/spdlog.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::io {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool has_png_signature(const std::string& bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0;
}
bool has_bmp_signature(const std::string& bytes) {
  return bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M';
}

uint32_t big_endian32(const std::string& b, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(b[at])) << 24 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 3]));
}
uint32_t little_endian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[at + static_cast<size_t>(k)]);
  return v;
}

// Why a PNG's chunk structure is broken ("" when it is whole): the chunks from the signature on
// (length, type, data, CRC) lie inside the file, IHDR comes first, an IDAT and the closing IEND
// are there, and the CRC of every critical chunk (IHDR, PLTE, IDAT, IEND: the ones libpng stops
// on) is right. The compressed data itself is left to libpng.
std::string png_structure_problem(const std::string& b) {
  size_t at = 8;
  bool first = true, idat = false;
  while (true) {
    if (at + 12 > b.size()) return "it ends inside a chunk header at byte " + std::to_string(b.size()) + ", before IEND";
    const uint32_t length = big_endian32(b, at);
    const std::string type = b.substr(at + 4, 4);
    if (length > 0x7fffffffu) return "chunk " + type + " has an invalid length";
    if (length > b.size() - at - 12)
      return "chunk " + type + " at byte " + std::to_string(at) + " needs " + std::to_string(length + 12) +
             " bytes but the file has " + std::to_string(b.size() - at) + " left";
    if (first && (type != "IHDR" || length != 13)) return "it does not start with an IHDR chunk";
    const bool critical = type[0] >= 'A' && type[0] <= 'Z';
    if (critical && ::crc32(::crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data() + at + 4), length + 4) !=
                        big_endian32(b, at + 8 + length))
      return "chunk " + type + " at byte " + std::to_string(at) + " fails its CRC check";
    first = false;
    if (type == "IDAT") idat = true;
    if (type == "IEND") return idat ? "" : "it has no image data (IDAT chunk)";
    at += 12 + length;
  }
}

// Why a BMP's headers do not fit the file ("" when they do): the file header, the DIB header, the
// offset of the pixels and (uncompressed) the rows of pixels, against the file size.
std::string bmp_structure_problem(const std::string& b) {
  if (b.size() < 18) return "it ends inside the file header (" + std::to_string(b.size()) + " bytes)";
  const uint32_t offset = little_endian(b, 10, 4), header = little_endian(b, 14, 4);
  if (header < 12 || header > b.size() - 14)
    return "its DIB header of " + std::to_string(header) + " bytes does not fit the file of " +
           std::to_string(b.size()) + " bytes";
  int64_t width = 0, height = 0;
  uint32_t bits = 0, compression = 0;
  if (header == 12) {  // BITMAPCOREHEADER
    width = little_endian(b, 18, 2);
    height = little_endian(b, 20, 2);
    bits = little_endian(b, 24, 2);
  } else {
    if (header < 16) return "its DIB header of " + std::to_string(header) + " bytes is too short";
    width = static_cast<int32_t>(little_endian(b, 18, 4));
    height = static_cast<int32_t>(little_endian(b, 22, 4));
    bits = little_endian(b, 28, 2);
    compression = header >= 20 ? little_endian(b, 30, 4) : 0;
  }
  if (width <= 0 || height == 0 || width > 1 << 20 || height > 1 << 20 || height < -(1 << 20))
    return "its image size " + std::to_string(width) + "x" + std::to_string(height) + " is invalid";
  if (offset < 14 + header || offset > b.size())
    return "its pixel data offset " + std::to_string(offset) + " lies outside the file of " +
           std::to_string(b.size()) + " bytes";
  if (compression == 0 || compression == 3 || compression == 6) {  // BI_RGB, BI_BITFIELDS, BI_ALPHABITFIELDS
    if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32)
      return "it has " + std::to_string(bits) + " bits per pixel";
    const uint64_t row = (static_cast<uint64_t>(width) * bits + 31) / 32 * 4;
    const uint64_t pixels = row * static_cast<uint64_t>(height < 0 ? -height : height);
    if (pixels > b.size() - offset)
      return "its " + std::to_string(width) + "x" + std::to_string(height < 0 ? -height : height) + " pixels need " +
             std::to_string(pixels) + " bytes from byte " + std::to_string(offset) + " but the file has " +
             std::to_string(b.size() - offset);
  }
  return "";
}

// Byte order of a TIFF file: "II" little endian, "MM" big endian.
uint64_t tiff_number(const std::string& b, size_t at, size_t bytes, bool big) {
  uint64_t v = 0;
  for (size_t k = 0; k < bytes; ++k)
    v = v << 8 | static_cast<unsigned char>(b[big ? at + k : at + bytes - 1 - k]);
  return v;
}

// A classic TIFF ("II*\0", "MM\0*") or a BigTIFF (43 in place of 42).
bool has_tiff_signature(const std::string& b) {
  if (b.size() < 4 || !((b[0] == 'I' && b[1] == 'I') || (b[0] == 'M' && b[1] == 'M'))) return false;
  const uint64_t version = tiff_number(b, 2, 2, b[0] == 'M');
  return version == 42 || version == 43;
}

// Why a TIFF's structure does not fit the file ("" when it does): the header, the first directory
// (IFD: the one OpenCV reads) and its entries, every entry's out-of-line values, and the strips or
// tiles it points to (offset + byte count of each) lie inside the file. A file cut short (a
// truncated download) or whose strips run past its end is caught here; what the strips hold
// (compressed data) is left to libtiff.
std::string tiff_structure_problem(const std::string& b) {
  const bool big = b[0] == 'M';
  const bool bigtiff = tiff_number(b, 2, 2, big) == 43;
  const size_t word = bigtiff ? 8 : 4;               // offsets and counts
  const size_t count_bytes = bigtiff ? 8 : 2;        // the entry count of a directory
  const size_t entry_bytes = bigtiff ? 20 : 12;
  const uint64_t size = b.size();
  const size_t header = bigtiff ? 16 : 8;
  if (size < header) return "it ends inside the TIFF header (" + std::to_string(size) + " bytes)";
  if (bigtiff && (tiff_number(b, 4, 2, big) != 8 || tiff_number(b, 6, 2, big) != 0))
    return "its BigTIFF header is invalid";
  const uint64_t ifd = tiff_number(b, bigtiff ? 8 : 4, word, big);
  if (ifd < header || ifd > size - count_bytes)
    return "its first directory (IFD) at byte " + std::to_string(ifd) + " lies outside the file of " +
           std::to_string(size) + " bytes";
  const uint64_t entries = tiff_number(b, ifd, count_bytes, big);
  if (entries == 0) return "its first directory (IFD) has no entries";
  if (entries > (size - ifd - count_bytes) / entry_bytes ||
      entries * entry_bytes + word > size - ifd - count_bytes)
    return "its first directory (IFD) at byte " + std::to_string(ifd) + " announces " + std::to_string(entries) +
           " entries, more than the file of " + std::to_string(size) + " bytes holds";
  // The values of one entry: where they lie (inline or at an offset) and how many.
  struct Values {
    uint64_t type = 0, count = 0, at = 0;  // at: the first value's byte
    size_t bytes = 0;                      // bytes per value; 0: a type this check does not know
  };
  const auto values_of = [&](uint64_t entry) {
    Values v;
    v.type = tiff_number(b, entry + 2, 2, big);
    v.count = tiff_number(b, entry + 4, word, big);
    static constexpr size_t kTypeBytes[19] = {0, 1, 1, 2, 4, 8, 1, 1, 2, 4, 8, 4, 8, 4, 0, 0, 8, 8, 8};
    v.bytes = v.type < 19 ? kTypeBytes[v.type] : 0;
    v.at = entry + 4 + word;
    return v;
  };
  Values offsets[2], counts[2];  // [0]: strips, [1]: tiles
  bool has_offsets[2] = {false, false}, has_counts[2] = {false, false};
  for (uint64_t k = 0; k < entries; ++k) {
    const uint64_t entry = ifd + count_bytes + k * entry_bytes;
    const uint64_t tag = tiff_number(b, entry, 2, big);
    Values v = values_of(entry);
    if (v.bytes == 0) continue;  // libtiff skips an entry of an unknown type
    if (v.count > size / v.bytes)
      return "its tag " + std::to_string(tag) + " announces " + std::to_string(v.count) +
             " values, more than the file of " + std::to_string(size) + " bytes holds";
    if (v.count * v.bytes > word) {
      v.at = tiff_number(b, v.at, word, big);
      if (v.at > size || v.count * v.bytes > size - v.at)
        return "the " + std::to_string(v.count * v.bytes) + " bytes of its tag " + std::to_string(tag) + " at byte " +
               std::to_string(v.at) + " run past the end of the file of " + std::to_string(size) + " bytes";
    }
    const int tiles = tag == 324 || tag == 325 ? 1 : 0;
    if (tag == 273 || tag == 324) offsets[tiles] = v, has_offsets[tiles] = true;  // StripOffsets, TileOffsets
    if (tag == 279 || tag == 325) counts[tiles] = v, has_counts[tiles] = true;    // StripByteCounts, TileByteCounts
  }
  const auto value = [&](const Values& v, uint64_t i) {
    return v.type == 3 || v.type == 4 || v.type == 16 ? tiff_number(b, v.at + i * v.bytes, v.bytes, big) : 0;
  };
  for (int tiles = 0; tiles < 2; ++tiles) {
    if (!has_offsets[tiles] || !has_counts[tiles]) continue;
    const char* kind = tiles == 1 ? "tile" : "strip";
    const Values& o = offsets[tiles];
    const Values& c = counts[tiles];
    for (uint64_t i = 0; i < std::min(o.count, c.count); ++i) {
      const uint64_t at = value(o, i), bytes = value(c, i);
      if (at > size || bytes > size - at)
        return "its " + std::string(kind) + " " + std::to_string(i) + " of " + std::to_string(o.count) + " needs " +
               std::to_string(bytes) + " bytes from byte " + std::to_string(at) + " but the file has " +
               (at > size ? std::string("only ") + std::to_string(size) + " bytes"
                          : std::to_string(size - at) + " left");
    }
  }
  if (!has_offsets[0] && !has_offsets[1]) return "its first directory (IFD) has no strips or tiles (no image data)";
  return "";
}

// A PNG, BMP or TIFF whose structure does not fit the file is refused here, so that the decoder
// never sees it and prints nothing of its own ("libpng error: …", "imdecode_(''): can't read header
// …", OpenCV's "TIFFReadEncodedStrip" warning) before binfuse's error (docs/reliability.md, F13).
void check_structure(const std::string& bytes, const std::filesystem::path& path, const std::string& what) {
  const std::string problem = has_png_signature(bytes)    ? png_structure_problem(bytes)
                              : has_bmp_signature(bytes)  ? bmp_structure_problem(bytes)
                              : has_tiff_signature(bytes) ? tiff_structure_problem(bytes)
                                                          : std::string();
  require(problem.empty(), what + " is truncated or corrupt: " + problem, path.string(),
          "regenerate or re-download the file");
}

// Decodes from memory by content (so that missing / unreadable / undecodable are told apart).
cv::Mat decode(const std::string& bytes, const std::filesystem::path& path, const std::string& what) {
  check_structure(bytes, path, what);
  const bool png = has_png_signature(bytes), bmp = has_bmp_signature(bytes), tiff = has_tiff_signature(bytes);
  require(png || bmp || tiff, what + " is not a PNG, BMP or TIFF file (unknown signature)", path.string(),
          "convert it to PNG (16-bit grey for depth, 8-bit for pictures) or to TIFF (float maps)");
  DecodedImage d;
  try {
    d = png ? decode_png(bytes, /*crcs_checked=*/true) : bmp ? decode_bmp(bytes) : decode_tiff(bytes);
  } catch (const std::bad_alloc&) {  // a header asking for more memory than there is
    throw Error(what + " needs more memory than the machine has free (its header asks for a very large image)",
                path.string(), "check that the file is what it should be; free memory or use a smaller image");
  } catch (const cv::Exception& e) {
    throw Error(what + " cannot be decoded: " + e.what(), path.string(), "regenerate or re-download the file");
  }
  require(!d.image.empty(), what + " cannot be decoded (corrupt, truncated or an unsupported variant): " + d.problem,
          path.string(), "regenerate or re-download the file, or convert it to a plain PNG or TIFF");
  return std::move(d.image);
}

}  // namespace

cv::Mat read_image_file(const std::filesystem::path& path, const std::string& what) {
  const std::string bytes = read_file_bytes(path, what);
  require(!bytes.empty(), what + " is an empty file", path.string(), "regenerate or re-download the file");
  return decode(bytes, path, what);
}

DepthStatistics depth_statistics(const DepthImage& depth_mm) {
  DepthStatistics s;
  for (int r = 0; r < depth_mm.rows; ++r) {
    const float* row = depth_mm[r];
    for (int c = 0; c < depth_mm.cols; ++c) {
      const float z = row[c];
      if (!std::isfinite(z)) ++s.non_finite;
      else if (z > 0.0f) ++s.valid;
      else if (z < 0.0f) ++s.negative;
      else ++s.zero;
    }
  }
  return s;
}

DepthImage sanitize_depth(const DepthImage& depth_mm) {
  DepthImage out(depth_mm.rows, depth_mm.cols);
  for (int r = 0; r < depth_mm.rows; ++r)
    for (int c = 0; c < depth_mm.cols; ++c)
      out(r, c) = is_valid_depth(depth_mm(r, c)) ? depth_mm(r, c) : 0.0f;
  return out;
}

DepthImage read_depth_png(const std::filesystem::path& path, double depth_unit_mm) {
  require(std::isfinite(depth_unit_mm) && depth_unit_mm > 0.0, "depth unit must be positive",
          path.string(), "set depth_unit (mm per PNG value) in the camera file or manifest");
  const std::string bytes = read_file_bytes(path, "depth image");
  require(!bytes.empty(), "depth image is an empty file", path.string(), "regenerate the file");
  require(has_png_signature(bytes), "depth image is not a PNG file (bad signature)", path.string(),
          "depth images must be 16-bit single-channel PNGs");
  const cv::Mat raw = decode(bytes, path, "depth image");
  require(raw.type() == CV_16UC1,
          "depth image must be 16-bit single-channel, found " + std::to_string(raw.channels()) +
              " channel(s) of " + std::to_string(8 * raw.elemSize1()) + " bit",
          path.string(), "write depth as a 16-bit grey PNG (value x depth_unit = mm)");
  DepthImage depth(raw.rows, raw.cols);
  const auto unit = static_cast<float>(depth_unit_mm);
  for (int r = 0; r < raw.rows; ++r) {
    const uint16_t* in = raw.ptr<uint16_t>(r);
    float* out = depth[r];
    for (int c = 0; c < raw.cols; ++c) out[c] = in[c] == 0 ? 0.0f : static_cast<float>(in[c]) * unit;
  }
  return depth;
}

void write_depth_png(const std::filesystem::path& path, const DepthImage& depth_mm,
                     double depth_unit_mm) {
  require(std::isfinite(depth_unit_mm) && depth_unit_mm > 0.0, "depth unit must be positive",
          path.string(), "pass the rig's depth_unit_mm (ROBI: 0.03125)");
  require(!depth_mm.empty(), "depth image is empty", path.string(), "pass a non-empty image");
  cv::Mat_<uint16_t> raw(depth_mm.rows, depth_mm.cols);
  DepthStatistics stats;
  double max_depth = 0.0;
  for (int r = 0; r < depth_mm.rows; ++r) {
    for (int c = 0; c < depth_mm.cols; ++c) {
      const float z = depth_mm(r, c);
      if (!std::isfinite(z)) {
        ++stats.non_finite;
        raw(r, c) = 0;
      } else if (z <= 0.0f) {
        ++(z < 0.0f ? stats.negative : stats.zero);
        raw(r, c) = 0;
      } else {
        ++stats.valid;
        // Rounded in double: z is a float, z / unit for a multiple of the unit is exact.
        const double units = std::round(static_cast<double>(z) / depth_unit_mm);
        max_depth = std::max(max_depth, static_cast<double>(z));
        // Per pixel: `if (...) throw`, so that no message is built for valid pixels.
        if (units > 65535.0)
          throw Error("depth " + std::to_string(z) + " mm at pixel (" + std::to_string(c) + ", " +
                          std::to_string(r) + ") exceeds 65535 units of " +
                          std::to_string(depth_unit_mm) + " mm",
                      path.string(), "use a larger depth unit or clip the depth range");
        raw(r, c) = static_cast<uint16_t>(std::max(1.0, units));
      }
    }
  }
  if (stats.non_finite > 0 || stats.negative > 0)
    spdlog::warn("{}: {} non-finite and {} negative depths written as 0 (no depth)", path.string(),
                 stats.non_finite, stats.negative);
  if (stats.valid == 0) spdlog::warn("{}: depth image has no valid pixel (empty view)", path.string());
  write_bytes_atomically(path, encode_png(raw, path.string()));
}

GrayImage read_gray_image(const std::filesystem::path& path) {
  const std::string bytes = read_file_bytes(path, "grey image");
  require(!bytes.empty(), "grey image is an empty file", path.string(), "regenerate the file");
  require(has_png_signature(bytes) || has_bmp_signature(bytes),
          "grey image is neither a PNG nor a BMP file (bad signature)", path.string(),
          "stereo images must be 8-bit BMP or PNG files");
  const cv::Mat image = decode(bytes, path, "grey image");
  require(image.depth() == CV_8U,
          "grey image must have 8 bits per channel, found " + std::to_string(8 * image.elemSize1()),
          path.string(), "convert the image to 8-bit grey");
  if (image.channels() == 1) return GrayImage(image);
  require(image.channels() == 3 || image.channels() == 4,
          "grey image has " + std::to_string(image.channels()) + " channels", path.string(),
          "convert the image to 8-bit grey");
  // A 24-bit BMP whose three channels are equal is grey already (no warning); a real colour
  // image is converted with ITU-R BT.601 weights and a warning.
  std::vector<cv::Mat> channels;
  cv::split(image, channels);
  const bool grey = cv::countNonZero(channels[0] != channels[1]) == 0 &&
                    cv::countNonZero(channels[1] != channels[2]) == 0;
  if (grey) return GrayImage(channels[0].clone());
  spdlog::warn("{}: {}-channel colour image converted to grey", path.string(), image.channels());
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return GrayImage(gray);
}

void write_gray_image(const std::filesystem::path& path, const GrayImage& image) {
  require(!image.empty(), "grey image is empty", path.string(), "pass a non-empty image");
  std::string extension = path.extension().string();
  for (char& ch : extension) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  require(extension == ".bmp" || extension == ".png",
          "grey images are written as .bmp or .png, not '" + extension + "'", path.string(),
          "use a .bmp or .png file name");
  write_bytes_atomically(path, extension == ".png" ? encode_png(image, path.string()) : encode_bmp(image, path.string()));
}

}  // namespace binfuse::io
