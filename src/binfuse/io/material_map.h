// The simulator's material map of a view (SPEC §11): Sim/Material/MATERIAL_<view>.png, 0 =
// nothing, 1 + index into the material names of Sim/scene.json. Real ROBI data has none.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "binfuse/io/robi.h"

namespace binfuse::io {

struct MaterialMap {
  cv::Mat_<uint8_t> ids;           // empty when the scene has no material map
  std::vector<std::string> names;  // names[id - 1]
};

// Empty when the scene has no material map or no Sim/scene.json (real data); throws
// binfuse::Error naming the file when one is there but unreadable.
MaterialMap load_material_map(const RobiScene& scene, size_t view);

}  // namespace binfuse::io
