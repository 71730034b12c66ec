#include "binfuse/sim/realism.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>

namespace binfuse::sim {

void DepthErrorStats::add(float raw, float exact, bool is_matchable) {
  ++pixels;
  if (is_matchable) ++matchable;
  if (!is_valid_depth(raw)) {
    ++missing;
    if (is_matchable) ++missing_matchable;
    return;
  }
  const double e = std::abs(static_cast<double>(raw) - exact);
  if (e > 1.0) ++above_1mm;
  if (e > 2.0) ++above_2mm;
  const auto bin = static_cast<size_t>(std::min(e / 0.01, 2000.0));
  ++histogram[bin];
}

double DepthErrorStats::median_error_mm() const {
  const int64_t with_depth = pixels - missing;
  if (with_depth <= 0) return std::numeric_limits<double>::quiet_NaN();
  int64_t seen = 0;
  for (size_t b = 0; b < histogram.size(); ++b) {
    seen += histogram[b];
    if (2 * seen >= with_depth) return (static_cast<double>(b) + 0.5) * 0.01;
  }
  return 20.0;
}

nlohmann::json DepthErrorStats::to_json() const {
  const double n = pixels > 0 ? static_cast<double>(pixels) : 1.0;
  const double median = median_error_mm();
  return {{"pixels", pixels},
          {"missing_share", static_cast<double>(missing) / n},
          {"matchable_share", static_cast<double>(matchable) / n},
          {"missing_of_matchable_share",
           matchable > 0 ? static_cast<double>(missing_matchable) / static_cast<double>(matchable) : 0.0},
          {"error_above_1mm_share", static_cast<double>(above_1mm) / n},
          {"error_above_2mm_share", static_cast<double>(above_2mm) / n},
          {"median_error_mm", std::isfinite(median) ? nlohmann::json(median) : nlohmann::json(nullptr)}};
}

void RealismReport::add_view(const DepthImage& raw, const DepthImage& sprayed, const DepthImage& exact,
                             const LabelImage& labels, const cv::Mat_<uint8_t>& material_ids,
                             const std::vector<Material>& materials,
                             const cv::Mat_<uint8_t>& right_visible) {
  ++views_;
  // The statistics a pixel feeds depend only on (background or object, material id): look the map
  // entries up once per view and pair, not per pixel (a string key per pixel cost more than the
  // statistics). Entries are created on first use, as before, so unused materials get no key.
  using Stats = std::array<DepthErrorStats, 2>;
  struct Target {
    bool resolved = false;
    Stats* by_class = nullptr;  // nullptr: the pixel is left out (the table)
    Stats* by_material = nullptr;
  };
  std::vector<std::array<Target, 2>> targets(materials.size());  // [material][object?]
  const auto target = [&](size_t material, bool object) -> const Target& {
    Target& t = targets[material][object ? 1 : 0];
    if (t.resolved) return t;
    t.resolved = true;
    const Material& m = materials[material];
    // The bin is the matte reference (its own key, so it does not mix with matte parts); the
    // table around it lies partly outside the working volume and is left out.
    if (!object && m.name != "bin") return t;
    t.by_class = &by_class_[object ? to_string(m.material_class) : std::string("bin")];
    t.by_material = &by_material_[m.name];
    return t;
  };
  for (int y = 0; y < exact.rows; ++y)
    for (int x = 0; x < exact.cols; ++x) {
      if (labels(y, x) < 0 || !is_valid_depth(exact(y, x)) || material_ids(y, x) == 0) continue;
      const Target& t = target(static_cast<size_t>(material_ids(y, x) - 1), labels(y, x) > 0);
      if (t.by_class == nullptr) continue;
      const bool matchable = right_visible.empty() || right_visible(y, x) != 0;
      (*t.by_class)[0].add(raw(y, x), exact(y, x), matchable);
      (*t.by_material)[0].add(raw(y, x), exact(y, x), matchable);
      if (!sprayed.empty()) {
        (*t.by_class)[1].add(sprayed(y, x), exact(y, x), matchable);
        (*t.by_material)[1].add(sprayed(y, x), exact(y, x), matchable);
      }
    }
}

nlohmann::json RealismReport::to_json() const {
  nlohmann::json j;
  j["views"] = views_;
  j["definition"] =
      "object pixels (exact depth and label > 0) of every view, and the bin's pixels as the matte "
      "reference (key 'bin'); missing = no raw depth; error = "
      "|raw - exact| along the optical axis; raw = Ensenso/Depth, sprayed = GT_Depth_Raw; "
      "matchable = also seen by the right camera (not occluded), missing_of_matchable = holes "
      "the matcher made";
  for (const auto& [name, s] : by_class_) j["by_class"][name] = {{"raw", s[0].to_json()}, {"sprayed", s[1].to_json()}};
  for (const auto& [name, s] : by_material_)
    j["by_material"][name] = {{"raw", s[0].to_json()}, {"sprayed", s[1].to_json()}};
  return j;
}

std::string format_realism(const nlohmann::json& r) {
  std::ostringstream out;
  out << fmt::format("realism over {} views (object pixels; raw depth vs exact; miss.m = missing among "
                     "pixels the right camera also sees):\n", r.value("views", 0));
  out << fmt::format("  {:<16} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} | {:>9} {:>9} {:>9} {:>10}\n",
                     "material", "pixels", "missing", "miss.m", ">1mm", ">2mm", "median", "spr.miss",
                     "spr.miss.m", "spr.>1mm", "spr.median");
  for (const char* group : {"by_class", "by_material"}) {
    if (!r.contains(group)) continue;
    for (const auto& [name, s] : r[group].items()) {
      const auto& a = s["raw"];
      const auto& b = s["sprayed"];
      const auto med = [](const nlohmann::json& x) {
        return x["median_error_mm"].is_null() ? std::string("-")
                                              : fmt::format("{:.3f} mm", x["median_error_mm"].get<double>());
      };
      out << fmt::format(
          "  {:<16} {:>9} {:>8.1f}% {:>8.1f}% {:>8.1f}% {:>8.1f}% {:>10} | {:>8.1f}% {:>8.1f}% {:>8.1f}% {:>10}\n",
          (std::string(group) == "by_class" ? "[" + name + "]" : name), a["pixels"].get<int64_t>(),
          100 * a["missing_share"].get<double>(), 100 * a["missing_of_matchable_share"].get<double>(),
          100 * a["error_above_1mm_share"].get<double>(), 100 * a["error_above_2mm_share"].get<double>(),
          med(a), 100 * b["missing_share"].get<double>(), 100 * b["missing_of_matchable_share"].get<double>(),
          100 * b["error_above_1mm_share"].get<double>(), med(b));
    }
  }
  return out.str();
}

}  // namespace binfuse::sim
