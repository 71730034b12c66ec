#include "binfuse/io/image_files.h"

#include <cctype>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::io {
namespace {

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

DepthImage read_depth_any(const std::filesystem::path& path, double depth_unit_mm) {
  const std::string ext = lower_extension(path);
  if (ext == ".png") return read_depth_png(path, depth_unit_mm);
  const cv::Mat m = read_image_file(path, "depth image");
  require(m.channels() == 1 && m.depth() == CV_32F, "a non-PNG depth map must be float32, one channel, mm",
          path.string(), "pass a 16-bit PNG (ROBI) or a float TIFF in mm");
  return DepthImage(m);
}

cv::Mat read_disparity(const std::filesystem::path& path) {
  cv::Mat m = read_image_file(path, "disparity image");
  require(m.channels() == 1, "the disparity image has " + std::to_string(m.channels()) + " channels",
          path.string(), "pass a single-channel disparity map (not a colour-coded picture)");
  return m;
}

void write_float_tiff(const std::filesystem::path& path, const FloatImage& image) {
  const std::string ext = lower_extension(path);
  require(ext == ".tif" || ext == ".tiff", "float maps are written as TIFF", path.string(), "name the output *.tiff");
  write_bytes_atomically(path, encode_tiff(image, path.string()));
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  require(lower_extension(path) == ".png", "pictures are written as PNG", path.string(), "name the output *.png");
  write_bytes_atomically(path, encode_png(image, path.string()));
}

}  // namespace binfuse::io
