#include "binfuse/sim/material.h"

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse::sim {

namespace {

// Values chosen so that the rendered images look like ROBI's Ensenso captures: chrome and
// polished steel are near-perfect mirrors with a weak diffuse part; zinc and brass are glossy with
// rougher lobes; plastic and sheet steel are mostly diffuse.
std::vector<Material> presets() {
  using MC = MaterialClass;
  return {
      {"matte", MC::matte, 0.70, 0.00, 0.80, 0.00},
      {"sprayed", MC::matte, 0.75, 0.00, 0.80, 0.00},
      {"bin", MC::matte, 0.45, 0.02, 0.60, 0.00},
      {"table", MC::matte, 0.30, 0.02, 0.60, 0.00},
      {"black_plastic", MC::matte, 0.08, 0.04, 0.35, 0.00},
      {"sheet_steel", MC::glossy, 0.35, 0.30, 0.30, 0.00},
      {"zinc", MC::high_gloss, 0.12, 0.60, 0.12, 0.45},
      {"brass", MC::high_gloss, 0.10, 0.70, 0.08, 0.60},
      {"nickel", MC::high_gloss, 0.08, 0.70, 0.06, 0.65},
      {"polished_steel", MC::high_gloss, 0.06, 0.80, 0.04, 0.75},
      {"chrome", MC::high_gloss, 0.03, 0.90, 0.02, 0.90},
  };
}

}  // namespace

std::string to_string(MaterialClass c) {
  switch (c) {
    case MaterialClass::matte: return "matte";
    case MaterialClass::glossy: return "glossy";
    case MaterialClass::high_gloss: return "high_gloss";
  }
  return "unknown";
}

void Material::validate() const {
  const std::string where = "material '" + name + "'";
  const auto unit = [](double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; };
  require(unit(albedo), "albedo must be in [0, 1]", where, "set albedo between 0 and 1");
  require(unit(specular_weight), "specular weight must be in [0, 1]", where,
          "set specular_weight between 0 and 1");
  require(unit(mirror_weight), "mirror weight must be in [0, 1]", where,
          "set mirror_weight between 0 and 1");
  require(std::isfinite(roughness) && roughness >= 1e-3 && roughness <= 1.0,
          "roughness must be in [0.001, 1]", where, "set roughness (GGX alpha) in [0.001, 1]");
}

Material material_preset(const std::string& name) {
  for (const Material& m : presets())
    if (m.name == name) return m;
  std::string known;
  for (const std::string& n : material_preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown material '" + name + "'", "material", "use one of: " + known);
}

std::vector<std::string> material_preset_names() {
  std::vector<std::string> names;
  for (const Material& m : presets()) names.push_back(m.name);
  return names;
}

Material sprayed_material() { return material_preset("sprayed"); }
Material bin_material() { return material_preset("bin"); }

}  // namespace binfuse::sim
