// The fusion methods (SPEC §6, §7 and the paper's tables): one enum and ONE table of their names
// (the strings of the CLI, of JSON files and of volume files) and labels (reports, plots, viewers).
// Strings become a FusionMethod only at the edges (CLI flags, JSON keys, volume headers) through
// fusion_method_from_string, which names the unknown word and the known ones.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace binfuse::fusion {

enum class FusionMethod {
  Tsdf,          // TSDF (SPEC §6), every observed voxel meshed
  TsdfWthr,      // TSDF, voxels with at least weight_threshold observations (the paper's W_thr)
  Psdf,          // the paper's probabilistic SDF ("Ours", SPEC §7)
  PsdfConstPi,   // ablation: constant pi (plain Vogiatzis)
  PsdfConstTau,  // ablation: constant tau
};

struct FusionMethodInfo {
  FusionMethod method;
  std::string_view name;   // "tsdf", "tsdf-wthr", "psdf", "psdf-const-pi", "psdf-const-tau"
  std::string_view label;  // for people: "TSDF w/ W_thr", "PSDF (ours)", ...
};

// Every method once, in the order of the paper's tables (TSDF, TSDF w/ W_thr, ours, the ablations).
const std::array<FusionMethodInfo, 5>& fusion_method_table();
std::vector<FusionMethod> all_fusion_methods();

std::string to_string(FusionMethod method);      // the name
std::string method_label(FusionMethod method);   // the label
// "tsdf, tsdf-wthr, psdf, psdf-const-pi, psdf-const-tau" (for help texts and errors).
std::string fusion_method_names();

std::optional<FusionMethod> find_fusion_method(std::string_view name);
// Throws binfuse::Error naming the unknown word, `where` (a flag, a JSON key, a file) and the names.
FusionMethod fusion_method_from_string(const std::string& name, const std::string& where);
// A comma-separated list ("tsdf,tsdf-wthr,psdf"; empty items are skipped), in the order given.
// Throws binfuse::Error naming `where` for an unknown name or a name listed twice.
std::vector<FusionMethod> fusion_methods_from_list(const std::string& list, const std::string& where);

// A name's label, or the name itself when it is no method (e.g. "gt-mesh", a mesh's file stem).
std::string method_label(std::string_view name);

bool is_psdf(FusionMethod method);
// The volume a method fuses into: TSDF w/ W_thr shares the TSDF volume (it only meshes it differently).
FusionMethod volume_method(FusionMethod method);

}  // namespace binfuse::fusion
