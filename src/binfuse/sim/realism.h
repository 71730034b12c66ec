// The simulator's own acceptance check (SPEC §11 "Realism check", issue 3 item 7): per material
// class and per material (plus the matte bin as reference, key "bin"), the share of object pixels without raw depth and with a raw depth error
// above 1 mm and 2 mm against the exact depth, and the median error; the same for the sprayed
// (all matte) depth. Written as Sim/realism.json and printed by `binfuse info`.
#pragma once

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/sim/material.h"

namespace binfuse::sim {

struct DepthErrorStats {
  int64_t pixels = 0;       // object pixels (exact depth valid, label > 0)
  int64_t missing = 0;      // no raw depth
  int64_t matchable = 0;    // pixels the right camera sees too (not occluded, inside its image)
  int64_t missing_matchable = 0;  // matchable pixels without raw depth
  int64_t above_1mm = 0;    // |raw - exact| > 1 mm
  int64_t above_2mm = 0;    // |raw - exact| > 2 mm
  std::vector<int64_t> histogram = std::vector<int64_t>(2001, 0);  // |error| in 0.01 mm bins, last = overflow

  void add(float raw_mm, float exact_mm, bool matchable);
  double median_error_mm() const;  // over pixels with raw depth; NaN when none
  nlohmann::json to_json() const;
};

class RealismReport {
 public:
  // Adds one view: raw and sprayed depth against the exact depth on object pixels; `material_ids`
  // (0 none, 1 + index) index `materials`; `right_visible` (right_visible_mask, may be empty)
  // separates holes a matcher cannot avoid (occlusion) from holes it makes.
  void add_view(const DepthImage& raw, const DepthImage& sprayed, const DepthImage& exact,
                const LabelImage& labels, const cv::Mat_<uint8_t>& material_ids,
                const std::vector<Material>& materials, const cv::Mat_<uint8_t>& right_visible = {});
  nlohmann::json to_json() const;
  const std::map<std::string, std::array<DepthErrorStats, 2>>& by_class() const { return by_class_; }

 private:
  std::map<std::string, std::array<DepthErrorStats, 2>> by_class_;     // [0] raw, [1] sprayed
  std::map<std::string, std::array<DepthErrorStats, 2>> by_material_;
  int views_ = 0;
};

// Human-readable table of a realism.json (for `binfuse info`).
std::string format_realism(const nlohmann::json& realism);

}  // namespace binfuse::sim
