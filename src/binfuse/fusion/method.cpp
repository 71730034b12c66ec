#include "binfuse/fusion/method.h"

#include <algorithm>
#include <sstream>

#include "binfuse/core/error.h"

namespace binfuse::fusion {

const std::array<FusionMethodInfo, 5>& fusion_method_table() {
  static const std::array<FusionMethodInfo, 5> table = {{
      {FusionMethod::Tsdf, "tsdf", "TSDF"},
      {FusionMethod::TsdfWthr, "tsdf-wthr", "TSDF w/ W_thr"},
      {FusionMethod::Psdf, "psdf", "PSDF (ours)"},
      {FusionMethod::PsdfConstPi, "psdf-const-pi", "PSDF, constant pi (ablation)"},
      {FusionMethod::PsdfConstTau, "psdf-const-tau", "PSDF, constant tau (ablation)"},
  }};
  return table;
}

namespace {
const FusionMethodInfo& info(FusionMethod method) {
  for (const auto& row : fusion_method_table())
    if (row.method == method) return row;
  throw Error("fusion method " + std::to_string(static_cast<int>(method)) + " is not in the method table",
              "fusion::FusionMethod", "add it to fusion_method_table() (src/binfuse/fusion/method.cpp)");
}
}  // namespace

std::vector<FusionMethod> all_fusion_methods() {
  std::vector<FusionMethod> out;
  for (const auto& row : fusion_method_table()) out.push_back(row.method);
  return out;
}

std::string to_string(FusionMethod method) { return std::string(info(method).name); }
std::string method_label(FusionMethod method) { return std::string(info(method).label); }

std::string fusion_method_names() {
  std::string s;
  for (const auto& row : fusion_method_table()) s += (s.empty() ? "" : ", ") + std::string(row.name);
  return s;
}

std::optional<FusionMethod> find_fusion_method(std::string_view name) {
  for (const auto& row : fusion_method_table())
    if (row.name == name) return row.method;
  return std::nullopt;
}

FusionMethod fusion_method_from_string(const std::string& name, const std::string& where) {
  const auto m = find_fusion_method(name);
  if (!m) throw Error("unknown fusion method '" + name + "'", where, "use one of " + fusion_method_names());
  return *m;
}

std::vector<FusionMethod> fusion_methods_from_list(const std::string& list, const std::string& where) {
  std::vector<FusionMethod> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    const FusionMethod m = fusion_method_from_string(item, where);
    require(std::find(out.begin(), out.end(), m) == out.end(), "method '" + item + "' is listed twice", where,
            "name each method once");
    out.push_back(m);
  }
  return out;
}

std::string method_label(std::string_view name) {
  const auto m = find_fusion_method(name);
  return m ? method_label(*m) : std::string(name);
}

bool is_psdf(FusionMethod method) {
  return method == FusionMethod::Psdf || method == FusionMethod::PsdfConstPi || method == FusionMethod::PsdfConstTau;
}

FusionMethod volume_method(FusionMethod method) {
  return method == FusionMethod::TsdfWthr ? FusionMethod::Tsdf : method;
}

}  // namespace binfuse::fusion
