// Meshes coloured by one of their per-vertex attributes (the paper's Fig. 10; `binfuse fuse
// --colour-by`): which attributes a method's meshes carry, and their turbo colours over a range.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/method.h"
#include "binfuse/io/ply.h"

namespace binfuse::fusion {

// The surface adapters' kAttributeNames: PSDF methods "sigma", "inlier_probability"; TSDF ones "weight".
std::vector<std::string> vertex_attribute_names(FusionMethod method);

struct AttributeColours {
  std::vector<io::Rgb> colours;  // one per vertex, io::turbo_colours
  float lo = 0.0f, hi = 1.0f;    // the range asked for (a range with hi <= lo is coloured over [lo, lo + 1])
};

// Default range: sigma [0, sigma_threshold_mm] (the PSDF surface gate), weight [0, the largest
// weight], any other attribute [0, 1]; `range` (lo, hi) replaces it. Throws binfuse::Error naming
// `where` and the mesh's attributes when the mesh has no attribute `attribute`.
AttributeColours colour_by_attribute(const Mesh& mesh, const std::string& attribute, double sigma_threshold_mm,
                                     const std::optional<std::pair<float, float>>& range, const std::string& where);

}  // namespace binfuse::fusion
