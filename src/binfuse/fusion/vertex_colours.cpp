#include "binfuse/fusion/vertex_colours.h"

#include <algorithm>

#include "binfuse/core/error.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {
namespace {

template <typename Surface>
std::vector<std::string> names_of() {
  return std::vector<std::string>(std::begin(Surface::kAttributeNames), std::end(Surface::kAttributeNames));
}

}  // namespace

std::vector<std::string> vertex_attribute_names(FusionMethod method) {
  return is_psdf(method) ? names_of<PsdfSurface>() : names_of<TsdfSurface>();
}

AttributeColours colour_by_attribute(const Mesh& mesh, const std::string& attribute, double sigma_threshold_mm,
                                     const std::optional<std::pair<float, float>>& range, const std::string& where) {
  const auto it = mesh.vertex_attributes.find(attribute);
  std::string available;
  for (const auto& [name, values] : mesh.vertex_attributes) available += (available.empty() ? "" : ", ") + name;
  require(it != mesh.vertex_attributes.end(), "the mesh has no vertex attribute '" + attribute + "'", where,
          "use one of: " + available);
  AttributeColours out;
  if (attribute == "sigma") out.hi = static_cast<float>(sigma_threshold_mm);
  if (attribute == "weight" && !it->second.empty()) out.hi = *std::max_element(it->second.begin(), it->second.end());
  if (range) std::tie(out.lo, out.hi) = *range;
  out.colours = io::turbo_colours(it->second, out.lo, out.hi > out.lo ? out.hi : out.lo + 1.0f);
  return out;
}

}  // namespace binfuse::fusion
