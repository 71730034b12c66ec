#include "confidence_io.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/camera_yaml.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/robi.h"
#include "binfuse/stereo/inlier_training.h"

namespace binfuse::cli {
namespace {

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

StereoRig read_rig(const std::string& camera, const std::string& right_camera) {
  require(!camera.empty(), "a depth map needs the camera (focal length, baseline, principal points)",
          "--camera", "give --camera <folder with Ensenso_*.yml> or --camera left.yml");
  if (std::filesystem::is_directory(camera)) return io::read_rig_from_camera_dir(camera);
  const io::CameraFile left = io::read_camera_yaml(camera);
  StereoRig rig;
  rig.left = left.camera;
  rig.right = right_camera.empty() ? left.camera : io::read_camera_yaml(right_camera).camera;
  rig.baseline_mm = left.baseline_mm;
  rig.depth_unit_mm = left.depth_unit_mm;
  rig.disparity_shift = left.disparity_shift;
  rig.validate(camera);
  return rig;
}

DepthImage read_depth_any(const std::filesystem::path& path, double depth_unit_mm) {
  const std::string ext = lower_extension(path);
  if (ext == ".png") return io::read_depth_png(path, depth_unit_mm);
  require(std::filesystem::is_regular_file(path), "depth file not found", path.string(),
          "check the path");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  require(!m.empty(), "cannot decode the depth image", path.string(),
          "pass a 16-bit PNG (ROBI) or a float TIFF in mm");
  require(m.channels() == 1 && m.depth() == CV_32F, "a non-PNG depth map must be float32, one channel, mm",
          path.string(), "pass a 16-bit PNG (ROBI) or a float TIFF in mm");
  return DepthImage(m);
}

cv::Mat read_disparity(const std::filesystem::path& path) {
  require(std::filesystem::is_regular_file(path), "disparity file not found", path.string(),
          "check the path");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  require(!m.empty(), "cannot decode the disparity image", path.string(),
          "pass an 8/16-bit PNG or a float TIFF");
  require(m.channels() == 1, "the disparity image has " + std::to_string(m.channels()) + " channels",
          path.string(), "pass a single-channel disparity map (not a colour-coded picture)");
  return m;
}

void write_float_tiff(const std::filesystem::path& path, const FloatImage& image) {
  const std::string ext = lower_extension(path);
  require(ext == ".tif" || ext == ".tiff", "float maps are written as TIFF", path.string(),
          "name the output *.tiff");
  std::vector<uint8_t> bytes;
  require(cv::imencode(".tiff", image, bytes), "TIFF encoding failed", path.string(),
          "check OpenCV's TIFF support");
  io::write_bytes_atomically(path, bytes);
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  require(lower_extension(path) == ".png", "pictures are written as PNG", path.string(),
          "name the output *.png");
  std::vector<uint8_t> bytes;
  require(cv::imencode(".png", image, bytes), "PNG encoding failed", path.string(), "");
  io::write_bytes_atomically(path, bytes);
}

void check_truth_option(const std::string& truth) { stereo::truth_depth_from_string(truth, "--truth"); }

DepthImage load_truth_depth(const io::RobiScene& scene, size_t view, const std::string& truth) {
  return stereo::load_truth_depth(scene, view, stereo::truth_depth_from_string(truth, "--truth"));
}

MaterialMap load_material_map(const io::RobiScene& scene, size_t view) {
  MaterialMap m;
  const auto png = scene.scene_dir / "Sim" / "Material" / ("MATERIAL_" + scene.views[view].name + ".png");
  const auto json = scene.scene_dir / "Sim" / "scene.json";
  if (!std::filesystem::exists(png) || !std::filesystem::exists(json)) return m;
  const cv::Mat ids = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  require(!ids.empty() && ids.type() == CV_8UC1, "material map is not an 8-bit single-channel PNG", png.string(),
          "re-run binfuse simulate");
  try {
    const auto j = nlohmann::json::parse(io::read_file_bytes(json, "simulator scene file"));
    for (const auto& mat : j.at("materials")) m.names.push_back(mat.at("name").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("cannot read the materials: ") + e.what(), json.string(), "re-run binfuse simulate");
  }
  m.ids = ids;
  return m;
}

void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config) {
  sub.add_option("--window", config.window_size_px, "NCC window side, px (odd)")->capture_default_str();
  sub.add_option("--sigma", config.mlm_sigma, "MLM sigma in cost units (c = 1 - NCC)")->capture_default_str();
  sub.add_option("--shift-margin", config.shift_margin_px,
                 "shifts searched beyond the assigned shifts' range, px")->capture_default_str();
}

}  // namespace binfuse::cli
