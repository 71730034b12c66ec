#include "binfuse/sim/sim_writer.h"

#include <cstring>
#include <opencv2/imgproc.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/image_files.h"
#include "binfuse/io/json_util.h"

namespace binfuse::sim {

void write_sim_view(const std::filesystem::path& scene_dir, const std::string& view,
                    const DepthImage& exact_depth, const LabelImage& labels,
                    const cv::Mat_<uint8_t>& material_ids, double depth_unit_mm) {
  const auto sim = scene_dir / "Sim";
  io::write_depth_png(sim / "Exact_Depth" / ("DEPTH_" + view + ".png"), exact_depth, depth_unit_mm);
  cv::Mat_<uint16_t> mask(labels.size(), uint16_t{0});
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (labels(y, x) > 0) mask(y, x) = static_cast<uint16_t>(std::min(labels(y, x), 65535));
  io::write_png(sim / "Mask" / ("MASK_" + view + ".png"), mask);
  io::write_png(sim / "Material" / ("MATERIAL_" + view + ".png"), material_ids);
}

void write_sim_json(const std::filesystem::path& scene_dir, const std::string& file_name,
                    const nlohmann::json& value) {
  io::write_json_file(scene_dir / "Sim" / file_name, value, 1);
}

void write_stl(const std::filesystem::path& path, const Mesh& mesh) {
  std::string bytes(80, '\0');
  const std::string header = "binfuse simulator mesh, mm";
  std::memcpy(bytes.data(), header.data(), header.size());
  const auto put = [&](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const auto count = static_cast<uint32_t>(mesh.triangles.size());
  put(&count, 4);
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    Eigen::Vector3f n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (const Eigen::Vector3f& v : {n, a, b, c}) put(v.data(), 12);
    const uint16_t attribute = 0;
    put(&attribute, 2);
  }
  io::write_bytes_atomically(path, bytes);
}

void write_preview(const std::filesystem::path& path, const GrayImage& left, const DepthImage& raw,
                   const DepthImage& exact, const LabelImage& labels) {
  // Depth colour range from the exact depth of the view.
  double z_min = 1e30, z_max = 0;
  for (int y = 0; y < exact.rows; ++y)
    for (int x = 0; x < exact.cols; ++x)
      if (is_valid_depth(exact(y, x)) && labels(y, x) >= 0)
        z_min = std::min(z_min, static_cast<double>(exact(y, x))), z_max = std::max(z_max, static_cast<double>(exact(y, x)));
  if (z_max <= z_min) z_min = 0, z_max = 1;
  cv::Mat_<uint8_t> depth8(raw.size(), uint8_t{0}), error8(raw.size(), uint8_t{0});
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      if (is_valid_depth(raw(y, x)))
        depth8(y, x) = static_cast<uint8_t>(std::clamp(255.0 * (z_max - raw(y, x)) / (z_max - z_min), 0.0, 255.0));
      if (is_valid_depth(raw(y, x)) && is_valid_depth(exact(y, x)))
        error8(y, x) = static_cast<uint8_t>(std::clamp(255.0 * std::abs(raw(y, x) - exact(y, x)) / 3.0, 0.0, 255.0));
    }
  cv::Mat depth_c, error_c, left_c;
  cv::applyColorMap(depth8, depth_c, cv::COLORMAP_TURBO);
  cv::applyColorMap(error8, error_c, cv::COLORMAP_JET);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      if (!is_valid_depth(raw(y, x))) depth_c.at<cv::Vec3b>(y, x) = {0, 0, 0};
      if (!is_valid_depth(raw(y, x)) && labels(y, x) > 0) error_c.at<cv::Vec3b>(y, x) = {0, 0, 0};
      else if (labels(y, x) <= 0) error_c.at<cv::Vec3b>(y, x) = {90, 90, 90};
    }
  cv::cvtColor(left, left_c, cv::COLOR_GRAY2BGR);
  cv::Mat strip;
  cv::hconcat(std::vector<cv::Mat>{left_c, depth_c, error_c}, strip);
  io::write_png(path, strip);
}

LabelImage read_sim_mask(const std::filesystem::path& scene_dir, const std::string& view) {
  const auto path = scene_dir / "Sim" / "Mask" / ("MASK_" + view + ".png");
  require(std::filesystem::exists(path), "missing mask image", path.string(), "re-run binfuse simulate for this scene");
  const cv::Mat m = io::read_image_file(path, "mask image");
  require(m.type() == CV_16UC1, "invalid mask image (not 16-bit, one channel)", path.string(),
          "re-run binfuse simulate for this scene");
  LabelImage labels;
  m.convertTo(labels, CV_32S);
  return labels;
}

DepthImage read_sim_exact_depth(const std::filesystem::path& scene_dir, const std::string& view,
                                double depth_unit_mm) {
  return io::read_depth_png(scene_dir / "Sim" / "Exact_Depth" / ("DEPTH_" + view + ".png"), depth_unit_mm);
}

}  // namespace binfuse::sim
