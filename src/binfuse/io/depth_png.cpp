#include "binfuse/io/depth_png.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::io {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool has_png_signature(const std::string& bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0;
}
bool has_bmp_signature(const std::string& bytes) {
  return bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M';
}

// Decodes with OpenCV from memory (so that missing / unreadable / undecodable are told apart).
cv::Mat decode(const std::string& bytes, const std::filesystem::path& path, const std::string& what) {
  cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1,
                  const_cast<char*>(bytes.data()));  // NOLINT: imdecode does not write
  cv::Mat image;
  try {
    image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(what + " cannot be decoded: " + e.what(), path.string(),
                "the file is corrupt or truncated; regenerate it");
  }
  require(!image.empty(), what + " cannot be decoded (corrupt or truncated)", path.string(),
          "regenerate or re-download the file");
  return image;
}

std::vector<uint8_t> encode(const cv::Mat& image, const std::string& extension,
                            const std::filesystem::path& path) {
  std::vector<uint8_t> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(extension, image, bytes);
  } catch (const cv::Exception& e) {
    throw Error(std::string("cannot encode the image: ") + e.what(), path.string(),
                "use a .png or .bmp file name");
  }
  require(ok, "cannot encode the image", path.string(), "use a .png or .bmp file name");
  return bytes;
}

}  // namespace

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
  write_bytes_atomically(path, encode(raw, ".png", path));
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
  write_bytes_atomically(path, encode(image, extension, path));
}

}  // namespace binfuse::io
