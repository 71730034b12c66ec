// Surface materials of the simulator (SPEC §11 "Reflection"): a Lambertian albedo plus a GGX
// microfacet lobe, and for glossy materials one mirror bounce. The presets are the materials of the
// ROBI parts (chrome, polished steel, zinc, brass, nickel, black plastic, sheet steel) and the matte
// bin; `sprayed()` is the matte coating of ROBI's GT_Depth_Raw capture.
#pragma once

#include <string>
#include <vector>

namespace binfuse::sim {

// Realism statistics and the paper's categories are grouped by these classes.
enum class MaterialClass { matte, glossy, high_gloss };

struct Material {
  std::string name;
  MaterialClass material_class = MaterialClass::matte;
  double albedo = 0.6;           // Lambertian reflectance in [0, 1]
  double specular_weight = 0.0;  // normal-incidence Fresnel reflectance F0 of the GGX lobe, [0, 1]
  double roughness = 0.5;        // GGX alpha (> 0); small = sharp highlights
  // Weight of the single mirror bounce in [0, 1] (0 = none). The reflected camera ray picks up the
  // projector-lit radiance of what it hits, times this weight and the Fresnel term.
  double mirror_weight = 0.0;

  bool has_mirror_bounce() const { return mirror_weight > 0.0; }
  // Throws binfuse::Error naming the material unless every field is in range.
  void validate() const;
};

std::string to_string(MaterialClass c);

// The named presets. Throws binfuse::Error listing the known names for an unknown one.
Material material_preset(const std::string& name);
std::vector<std::string> material_preset_names();
// ROBI's "sprayed" coating: every part matte white (GT_Depth_Raw).
Material sprayed_material();
// The bin: matte grey plastic.
Material bin_material();

}  // namespace binfuse::sim
