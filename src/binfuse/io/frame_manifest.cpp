#include "binfuse/io/frame_manifest.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/json_util.h"

namespace binfuse::io {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "binfuse-frame-manifest";

double get_number(const nlohmann::json& j, const char* key, const std::string& where,
                  std::optional<double> fallback) {
  if (!j.contains(key)) {
    require(fallback.has_value(), std::string("missing key '") + key + "'", where,
            "see docs/data-format.md, frame manifest");
    return *fallback;
  }
  require(j[key].is_number(), std::string("key '") + key + "' is not a number", where,
          "write a plain number");
  const double v = j[key].get<double>();
  require(std::isfinite(v), std::string("key '") + key + "' is not finite", where,
          "write a finite number");
  return v;
}

std::string get_string(const nlohmann::json& j, const char* key, const std::string& where,
                       std::optional<std::string> fallback) {
  if (!j.contains(key)) {
    require(fallback.has_value(), std::string("missing key '") + key + "'", where,
            "see docs/data-format.md, frame manifest");
    return *fallback;
  }
  require(j[key].is_string(), std::string("key '") + key + "' is not a string", where,
          "write a JSON string");
  return j[key].get<std::string>();
}

fs::path resolve(const fs::path& root, const std::string& relative) {
  const fs::path p(relative);
  return p.is_absolute() ? p : root / p;
}

}  // namespace

std::array<double, 16> read_pose_text_file(const fs::path& path) {
  const std::string text = read_file_bytes(path, "pose file");
  std::istringstream in(text);
  std::array<double, 16> values{};
  for (size_t i = 0; i < 16; ++i) {
    std::string token;
    require(static_cast<bool>(in >> token),
            "pose file has " + std::to_string(i) + " numbers instead of 16", path.string(),
            "write the 4x4 matrix row by row, 16 numbers");
    try {
      size_t used = 0;
      values[i] = std::stod(token, &used);
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (...) {
      throw Error("pose file entry '" + token + "' is not a number", path.string(),
                  "write 16 numbers, row-major 4x4");
    }
  }
  std::string extra;
  require(!(in >> extra), "pose file has more than 16 entries", path.string(),
          "write exactly 16 numbers, row-major 4x4");
  return values;
}

FrameManifest read_frame_manifest(const fs::path& path, const ManifestReadOptions& options) {
  const nlohmann::json j = read_json_file(path);
  const std::string where = path.string();
  require(j.is_object(), "manifest is not a JSON object", where, "see docs/data-format.md");
  FrameManifest m;
  m.manifest_path = fs::absolute(path);
  if (j.contains("format"))
    require(j["format"] == kFormat, "manifest 'format' is not \"" + std::string(kFormat) + "\"",
            where, "this is not a binfuse frame manifest");
  if (j.contains("version"))
    require(j["version"] == 1, "manifest version is not 1", where,
            "this binfuse reads manifest version 1");
  m.description = get_string(j, "description", where, std::string());

  // Paths: relative to --data-root when given, else to the manifest's "root" (itself relative to
  // the manifest's folder), else to the manifest's folder.
  const fs::path manifest_dir = m.manifest_path.parent_path();
  if (options.data_root) {
    m.data_root = fs::absolute(*options.data_root);
  } else if (j.contains("root")) {
    m.data_root = resolve(manifest_dir, get_string(j, "root", where, std::nullopt));
  } else {
    m.data_root = manifest_dir;
  }
  m.data_root = fs::weakly_canonical(m.data_root);
  require(fs::is_directory(m.data_root), "data root folder does not exist", m.data_root.string(),
          "pass --data-root <folder holding the frames> or fix the manifest's 'root' (" + where + ")");

  require(j.contains("camera") && j["camera"].is_object(), "missing object 'camera'", where,
          "give \"camera\": {\"width\", \"height\", \"fx\", \"fy\", \"cx\", \"cy\"}");
  const nlohmann::json& cam = j["camera"];
  const std::string cam_where = where + " (camera)";
  const double width = get_number(cam, "width", cam_where, std::nullopt);
  const double height = get_number(cam, "height", cam_where, std::nullopt);
  require(width == std::floor(width) && height == std::floor(height) && width > 0 && height > 0 &&
              width < 1e6 && height < 1e6,
          "width and height must be positive integers", cam_where, "give the image size in pixels");
  m.camera.width = static_cast<int>(width);
  m.camera.height = static_cast<int>(height);
  m.camera.fx = get_number(cam, "fx", cam_where, std::nullopt);
  m.camera.fy = get_number(cam, "fy", cam_where, std::nullopt);
  m.camera.cx = get_number(cam, "cx", cam_where, std::nullopt);
  m.camera.cy = get_number(cam, "cy", cam_where, std::nullopt);
  // Named in the manifest's terms (F12): the camera is an object of this file, not a camera file.
  for (const auto& [key, value] : {std::pair<const char*, double>{"fx", m.camera.fx}, {"fy", m.camera.fy}})
    require(value > 0.0, std::string(key) + " must be positive (it is " + fmt::format("{}", value) + ")", cam_where,
            std::string("give the focal length ") + key + " in pixels, > 0, in the manifest's \"camera\" object");
  m.camera.validate(cam_where);

  m.depth_scale_mm_per_unit = get_number(j, "depth_scale_mm_per_unit", where, std::nullopt);
  require(m.depth_scale_mm_per_unit > 0.0, "depth_scale_mm_per_unit must be positive", where,
          "mm per depth PNG value: 1 for Kinect/7-Scenes, 0.03125 for ROBI");
  m.depth_min_mm = get_number(j, "depth_min_mm", where, 0.0);
  m.depth_max_mm = get_number(j, "depth_max_mm", where, 1e9);
  require(m.depth_min_mm >= 0.0 && m.depth_max_mm > m.depth_min_mm,
          "depth range must satisfy 0 <= depth_min_mm < depth_max_mm", where,
          "fix depth_min_mm / depth_max_mm");
  if (j.contains("invalid_raw_values")) {
    require(j["invalid_raw_values"].is_array(), "invalid_raw_values is not an array", where,
            "write e.g. [65535]");
    for (const auto& v : j["invalid_raw_values"]) {
      require(v.is_number_integer() && v.get<int64_t>() >= 0 && v.get<int64_t>() <= 65535,
              "invalid_raw_values entries must be integers 0..65535", where, "write e.g. [65535]");
      m.invalid_raw_values.push_back(v.get<int>());
    }
  }

  const std::string convention = get_string(j, "pose_convention", where, std::nullopt);
  if (convention == "T_world_camera") m.pose_convention = PoseConvention::T_world_camera;
  else if (convention == "T_camera_world") m.pose_convention = PoseConvention::T_camera_world;
  else
    throw Error("pose_convention '" + convention + "' is unknown", where,
                "use \"T_world_camera\" (camera-to-world) or \"T_camera_world\" (world-to-camera)");
  const std::string unit = get_string(j, "pose_unit", where, std::nullopt);
  if (unit == "mm") m.pose_unit = PoseUnit::millimetre;
  else if (unit == "m") m.pose_unit = PoseUnit::metre;
  else throw Error("pose_unit '" + unit + "' is unknown", where, "use \"m\" or \"mm\"");

  m.pose_rotation_tolerance = get_number(j, "pose_rotation_tolerance", where, 1e-4);
  require(m.pose_rotation_tolerance > 0.0 && m.pose_rotation_tolerance <= 0.1,
          "pose_rotation_tolerance must be in (0, 0.1]", where,
          "the default 1e-4 suits poses printed with 6+ digits; 1e-3 tolerates slightly scaled ones");

  require(j.contains("frames") && j["frames"].is_array() && !j["frames"].empty(),
          "manifest has no frames", where, "give \"frames\": [{\"depth\": ..., \"pose\": ...}, ...]");
  // A frame's name is how views are chosen and reported (--views frame-000150, the per-view lines):
  // two frames of one name would be fused or selected as one (docs/reliability.md, F11).
  std::map<std::string, size_t> index_of_name;
  for (size_t i = 0; i < j["frames"].size(); ++i) {
    const nlohmann::json& f = j["frames"][i];
    const std::string fwhere = where + " (frames[" + std::to_string(i) + "])";
    require(f.is_object(), "frame is not a JSON object", fwhere,
            "write {\"depth\": \"file.png\", \"pose\": \"file.txt\" or [16 numbers]}");
    ManifestFrame frame;
    frame.depth_path = resolve(m.data_root, get_string(f, "depth", fwhere, std::nullopt));
    frame.name = get_string(f, "name", fwhere, frame.depth_path.stem().string());
    if (const auto [first, inserted] = index_of_name.emplace(frame.name, i); !inserted) {
      const std::string from_depth =
          f.contains("name") ? std::string() : " (frames[" + std::to_string(i) + "] is named after its depth file)";
      throw Error("frames[" + std::to_string(first->second) + "] and frames[" + std::to_string(i) +
                      "] have the same name '" + frame.name + "'" + from_depth,
                  where, "give each frame its own \"name\" (a frame without one is named after its depth file)");
    }
    require(fs::is_regular_file(frame.depth_path), "depth image does not exist",
            frame.depth_path.string(),
            "check the manifest " + fwhere + " and the data root (--data-root)");
    require(f.contains("pose"), "frame has no 'pose'", fwhere,
            "give a pose file name or 16 numbers (row-major 4x4)");
    const nlohmann::json& pose = f["pose"];
    if (pose.is_string()) {
      frame.pose_path = resolve(m.data_root, pose.get<std::string>());
      require(fs::is_regular_file(*frame.pose_path), "pose file does not exist",
              frame.pose_path->string(), "check the manifest " + fwhere + " and the data root");
    } else {
      // Checked for shape and rigidity now (units and convention do not change rigidity).
      // Raw numbers are kept; the rigidity check (with the manifest's tolerance) runs now.
      require(pose.is_array() && pose.size() == 16, "inline pose must be 16 numbers", fwhere,
              "write 16 numbers, row-major 4x4, or a pose file name");
      std::array<double, 16> values{};
      for (size_t k = 0; k < 16; ++k) {
        require(pose[k].is_number(), "inline pose entry is not a number", fwhere,
                "write 16 numbers, row-major 4x4");
        values[k] = pose[k].get<double>();
      }
      pose_from_row_major(values, fwhere + " pose", RigidityCheck{m.pose_rotation_tolerance});
      frame.pose_inline = values;
    }
    m.frames.push_back(std::move(frame));
  }
  return m;
}

DepthImage FrameManifest::load_depth(size_t frame) const {
  require(frame < frames.size(),
          "frame index " + std::to_string(frame) + " is out of range (" +
              std::to_string(frames.size()) + " frames)",
          manifest_path.string(), "use an index below the number of frames");
  const fs::path& path = frames[frame].depth_path;
  DepthImage depth = read_depth_png(path, depth_scale_mm_per_unit);
  require(depth.cols == camera.width && depth.rows == camera.height,
          "depth image is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
              " but the manifest's camera is " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height),
          path.string(), "fix the manifest's camera width/height (" + manifest_path.string() + ")");
  // Raw marker values and out-of-range depths are invalid (0).
  const auto lo = static_cast<float>(depth_min_mm);
  const auto hi = static_cast<float>(depth_max_mm);
  std::vector<float> markers;
  for (int v : invalid_raw_values)
    markers.push_back(static_cast<float>(v) * static_cast<float>(depth_scale_mm_per_unit));
  size_t valid = 0;
  for (int r = 0; r < depth.rows; ++r) {
    float* row = depth[r];
    for (int c = 0; c < depth.cols; ++c) {
      float& z = row[c];
      if (z == 0.0f) continue;
      bool invalid = z < lo || z > hi;
      for (float marker : markers) invalid = invalid || z == marker;
      if (invalid) z = 0.0f;
      else ++valid;
    }
  }
  if (valid == 0) spdlog::warn("{}: no valid depth (empty view)", path.string());
  return depth;
}

Pose FrameManifest::load_pose(size_t frame) const {
  require(frame < frames.size(), "frame index out of range", manifest_path.string(),
          "use an index below the number of frames");
  const ManifestFrame& f = frames[frame];
  const std::string where = f.pose_path ? f.pose_path->string()
                                        : manifest_path.string() + " (frame " + f.name + " pose)";
  const std::array<double, 16> values = f.pose_path ? read_pose_text_file(*f.pose_path) : *f.pose_inline;
  Pose pose = pose_from_row_major(values, where, RigidityCheck{pose_rotation_tolerance});
  if (pose_unit == PoseUnit::metre) pose.translation() *= 1000.0;
  if (pose_convention == PoseConvention::T_camera_world) pose = pose.inverse(Eigen::Isometry);
  return pose;
}

}  // namespace binfuse::io
