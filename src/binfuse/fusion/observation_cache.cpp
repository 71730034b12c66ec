#include "binfuse/fusion/observation_cache.h"

#include <spdlog/spdlog.h>

#include <cstring>
#include <fmt/format.h>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::fusion {
namespace {

constexpr char kMagic[8] = {'B', 'I', 'N', 'F', 'U', 'S', 'E', 'O'};
constexpr uint32_t kVersion = 1;

std::string file_stamp(const std::filesystem::path& p) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (ec) return p.string() + ":missing";
  const auto time = std::filesystem::last_write_time(p, ec).time_since_epoch().count();
  return fmt::format("{}:{}:{}", std::filesystem::absolute(p).string(), size, static_cast<long long>(time));
}

std::string settings_text(const ObservationConfig& c) {
  const auto& s = c.confidence;
  const auto& g = c.geometry;
  return fmt::format("conf {} {} {} {}|geo {} {} {} {} {} {} {}", s.window_size_px, s.mlm_sigma, s.shift_margin_px,
                     s.left_right_baseline, g.neighbours, geometry::to_string(g.form), g.sigma_min_mm,
                     geometry::to_string(g.direction), g.max_incidence_deg, g.initial_window_radius_px,
                     g.max_window_radius_px);
}

void append_map(std::string& out, const FloatImage& m) {
  const FloatImage c = m.isContinuous() ? m : FloatImage(m.clone());
  out.append(reinterpret_cast<const char*>(c.ptr<float>(0)), c.total() * sizeof(float));
}

}  // namespace

bool decode_observation_entry(const std::string& bytes, int rows, int cols, FloatImage& sigma_mm,
                              FloatImage& inlier_probability, FloatImage& confidence) {
  if (rows <= 0 || cols <= 0) return false;
  const size_t pixels = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  const size_t header = sizeof(kMagic) + 3 * sizeof(uint32_t);
  const size_t expected = header + 3 * pixels * sizeof(float) + sizeof(uint64_t);
  if (bytes.size() != expected || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) return false;
  uint32_t version = 0, width = 0, height = 0;
  uint64_t stored = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&width, bytes.data() + 12, 4);
  std::memcpy(&height, bytes.data() + 16, 4);
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (version != kVersion || width != static_cast<uint32_t>(cols) || height != static_cast<uint32_t>(rows) ||
      fnv1a(bytes.data(), bytes.size() - 8) != stored)
    return false;
  FloatImage* maps[3] = {&sigma_mm, &inlier_probability, &confidence};
  for (size_t k = 0; k < 3; ++k) {
    *maps[k] = FloatImage(rows, cols);
    std::memcpy(maps[k]->ptr<float>(0), bytes.data() + header + k * pixels * sizeof(float), pixels * sizeof(float));
  }
  return true;
}

ObservationCache::ObservationCache(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  require(!ec && std::filesystem::is_directory(dir_), "cannot create the observation cache folder", dir_.string(),
          "give a writable folder to --observation-cache");
}

std::filesystem::path ObservationCache::entry_path(const io::RobiScene& scene, size_t view,
                                                   const stereo::InlierModel& model,
                                                   const ObservationConfig& config) const {
  const std::string key_text = file_stamp(scene.depth_path(view)) + "|" + file_stamp(scene.pattern_path(view, false)) +
                               "|" + file_stamp(scene.pattern_path(view, true)) + "|" + model.to_json() + "|" +
                               settings_text(config);
  const uint64_t key = fnv1a(key_text.data(), key_text.size());
  return dir_ / fmt::format("OBS_{}_{:016x}.bin", scene.views[view].name, key);
}

Observation ObservationCache::get(const io::RobiScene& scene, size_t view, const stereo::InlierModel& model,
                                  const ObservationConfig& config) {
  require(view < scene.views.size(), "view index out of range", scene.scene_dir.string(), "check --views");
  const std::filesystem::path path = entry_path(scene, view, model, config);
  if (std::filesystem::exists(path)) {
    try {
      const std::string bytes = io::read_file_bytes(path, "observation cache entry");
      Observation obs;
      obs.name = scene.views[view].name;
      obs.depth_mm = scene.load_depth(view);
      obs.camera = scene.rig.left;
      obs.T_world_camera = scene.views[view].T_world_camera;
      if (decode_observation_entry(bytes, obs.depth_mm.rows, obs.depth_mm.cols, obs.sigma_mm, obs.inlier_probability,
                                   obs.confidence)) {
        obs.validate(path.string());
        ++hits_;
        return obs;
      }
      spdlog::warn("{}: damaged observation cache entry, computing the view again", path.string());
    } catch (const Error& e) {
      spdlog::warn("{}: unusable observation cache entry ({}), computing the view again", path.string(), e.what());
    }
  }
  ++misses_;
  Observation obs = build_observation(scene, view, model, config);
  if (obs.confidence.empty()) obs.confidence = FloatImage(obs.depth_mm.size(), std::nanf(""));
  std::string out(kMagic, sizeof(kMagic));
  const uint32_t header[3] = {kVersion, static_cast<uint32_t>(obs.depth_mm.cols), static_cast<uint32_t>(obs.depth_mm.rows)};
  out.append(reinterpret_cast<const char*>(header), sizeof(header));
  append_map(out, obs.sigma_mm);
  append_map(out, obs.inlier_probability);
  append_map(out, obs.confidence);
  const uint64_t checksum = fnv1a(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&checksum), sizeof(checksum));
  io::write_bytes_atomically(path, out);
  return obs;
}

}  // namespace binfuse::fusion
