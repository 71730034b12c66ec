#include "binfuse/io/camera_yaml.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <fmt/format.h>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::io {
namespace {

double number(const YAML::Node& root, const char* key, const std::filesystem::path& path,
              std::optional<double> fallback) {
  const YAML::Node node = root[key];
  if (!node || node.IsNull()) {
    require(fallback.has_value(), std::string("camera file lacks the key '") + key + "'",
            path.string(), "add it (flat keys: depth_unit width height fx fy cx cy baseline)");
    return *fallback;
  }
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(std::string("camera file key '") + key + "' is not a number", path.string(),
                "write a plain number");
  }
  require(std::isfinite(value), std::string("camera file key '") + key + "' is not finite",
          path.string(), "write a finite number");
  return value;
}

int integer(const YAML::Node& root, const char* key, const std::filesystem::path& path) {
  const double v = number(root, key, path, std::nullopt);
  require(v == std::floor(v) && v > 0.0 && v < 1e6,
          std::string("camera file key '") + key + "' must be a positive integer", path.string(),
          "write the image size in pixels");
  return static_cast<int>(v);
}

}  // namespace

CameraFile read_camera_yaml(const std::filesystem::path& path) {
  std::string text = read_file_bytes(path, "camera file");
  // OpenCV FileStorage writes a non-standard "%YAML:1.0" directive that yaml-cpp rejects.
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, std::min(text.find('\n'), text.size()));
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(std::string("camera file is not valid YAML: ") + e.what(), path.string(),
                "write flat keys 'name: value'");
  }
  require(root.IsMap(), "camera file is not a YAML map of flat keys", path.string(),
          "write flat keys: depth_unit width height fx fy cx cy baseline disparity_shift");
  CameraFile file;
  file.camera.width = integer(root, "width", path);
  file.camera.height = integer(root, "height", path);
  file.camera.fx = number(root, "fx", path, std::nullopt);
  file.camera.fy = number(root, "fy", path, std::nullopt);
  file.camera.cx = number(root, "cx", path, std::nullopt);
  file.camera.cy = number(root, "cy", path, std::nullopt);
  file.baseline_mm = number(root, "baseline", path, 101.1839);
  // The public toolkit's Ensenso_LEFT.yml spells it depth_scale; Ensenso_DEPTH.yml depth_unit.
  file.depth_unit_mm = root["depth_unit"] ? number(root, "depth_unit", path, 0.03125)
                                          : number(root, "depth_scale", path, 0.03125);
  file.disparity_shift = number(root, "disparity_shift", path, 0.0);
  // Not a ROBI key: binfuse writes it for scaled (simulated) rigs so that a round trip keeps it.
  file.camera.scaling = number(root, "scaling", path, 1.0);
  file.camera.validate(path.string());
  require(file.baseline_mm > 0.0, "baseline must be positive", path.string(),
          "write the stereo baseline in mm (Ensenso: 101.1839)");
  require(file.depth_unit_mm > 0.0, "depth_unit must be positive", path.string(),
          "write mm per depth PNG value (ROBI: 0.03125)");
  return file;
}

void write_camera_yaml(const std::filesystem::path& path, const CameraFile& file) {
  file.camera.validate(path.string());
  // {} formats doubles with the shortest representation that reads back identically.
  const std::string text = fmt::format(
      "depth_unit: {}\nwidth: {}\nheight: {}\nfx: {}\nfy: {}\ncx: {}\ncy: {}\nbaseline: {}\n"
      "disparity_shift: {}\n",
      file.depth_unit_mm, file.camera.width, file.camera.height, file.camera.fx, file.camera.fy,
      file.camera.cx, file.camera.cy, file.baseline_mm, file.disparity_shift);
  const std::string scaling =
      file.camera.scaling == 1.0 ? "" : fmt::format("scaling: {}\n", file.camera.scaling);
  write_bytes_atomically(path, text + scaling);
}

}  // namespace binfuse::io
