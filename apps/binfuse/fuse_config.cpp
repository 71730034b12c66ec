#include "fuse_config.h"

#include <fstream>
#include <functional>
#include <limits>
#include <type_traits>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::cli {
namespace {

// One row per field: flag, JSON key, and how to read / write the value.
struct Field {
  std::string flag;
  std::string key;
  std::function<void(const nlohmann::json&, FuseConfig&)> read;
  std::function<nlohmann::json(const FuseConfig&)> write;
};

// An integer field takes a JSON integer only: nlohmann's get<int>() would read "threads": 1.5 as 1
// (F11) and wrap a number past the type's range. The problem, for apply_config_file to report with
// the file and the key.
struct NotAnInteger {
  std::string problem;
};

template <typename T>
T get_value(const nlohmann::json& j) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (j.is_number_float()) throw NotAnInteger{"must be an integer (it is " + j.dump() + ")"};
    if (j.is_number_integer()) {
      const bool fits = j.is_number_unsigned()
                            ? j.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max())
                            : j.get<int64_t>() >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
                                  j.get<int64_t>() <= static_cast<int64_t>(std::numeric_limits<T>::max());
      if (!fits)
        throw NotAnInteger{"must be an integer from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
                           std::to_string(std::numeric_limits<T>::max()) + " (it is " + j.dump() + ")"};
    }
  }
  return j.get<T>();  // another type: nlohmann's type_error
}

template <typename T, typename Get>
Field field(std::string flag, std::string key, Get get) {
  return Field{std::move(flag), key,
               [get](const nlohmann::json& j, FuseConfig& c) { get(c) = get_value<T>(j); },
               [get](const FuseConfig& c) { return nlohmann::json(get(const_cast<FuseConfig&>(c))); }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      Field{"--method", "method",
            [](const nlohmann::json& j, FuseConfig& c) {
              c.method = fusion::fusion_method_from_string(j.get<std::string>(), "method");
            },
            [](const FuseConfig& c) { return nlohmann::json(fusion::to_string(c.method)); }},
      field<double>("--voxel-mm", "voxel_size_mm", [](FuseConfig& c) -> double& { return c.grid.voxel_size_mm; }),
      field<int>("--block-size", "block_size", [](FuseConfig& c) -> int& { return c.grid.block_size; }),
      field<double>("--truncation-mm", "truncation_mm", [](FuseConfig& c) -> double& { return c.integration.truncation_mm; }),
      field<double>("--depth-min-mm", "depth_min_mm", [](FuseConfig& c) -> double& { return c.integration.depth_min_mm; }),
      field<double>("--depth-max-mm", "depth_max_mm", [](FuseConfig& c) -> double& { return c.integration.depth_max_mm; }),
      Field{"--sdf-distance", "sdf_distance",
            [](const nlohmann::json& j, FuseConfig& c) {
              c.integration.distance = fusion::sdf_distance_from_string(j.get<std::string>(), "sdf_distance");
            },
            [](const FuseConfig& c) { return nlohmann::json(fusion::to_string(c.integration.distance)); }},
      field<double>("--max-incidence-deg", "max_incidence_deg", [](FuseConfig& c) -> double& { return c.integration.max_incidence_deg; }),
      field<double>("--max-weight", "max_weight", [](FuseConfig& c) -> double& { return c.tsdf.max_weight; }),
      field<double>("--weight-threshold", "weight_threshold", [](FuseConfig& c) -> double& { return c.tsdf.weight_threshold; }),
      field<double>("--kappa", "kappa", [](FuseConfig& c) -> double& { return c.psdf.kappa; }),
      field<double>("--constant-tau-mm", "constant_tau_mm", [](FuseConfig& c) -> double& { return c.psdf.constant_tau_mm; }),
      field<double>("--min-tau-mm", "min_tau_mm", [](FuseConfig& c) -> double& { return c.psdf.min_tau_mm; }),
      field<double>("--sigma-threshold-mm", "sigma_threshold_mm", [](FuseConfig& c) -> double& { return c.sigma_threshold_mm; }),
      field<double>("--inlier-threshold", "inlier_threshold", [](FuseConfig& c) -> double& { return c.inlier_threshold; }),
      field<std::string>("--inlier-model", "inlier_model", [](FuseConfig& c) -> std::string& { return c.inlier_model; }),
      field<double>("--max-memory-mb", "max_memory_mb", [](FuseConfig& c) -> double& { return c.grid.max_memory_mb; }),
      field<bool>("--skip-views-over-budget", "skip_views_over_budget",
                  [](FuseConfig& c) -> bool& { return c.grid.skip_views_over_budget; }),
      field<std::string>("--views", "views", [](FuseConfig& c) -> std::string& { return c.views; }),
      field<int>("--threads", "threads", [](FuseConfig& c) -> int& { return c.threads; }),
  };
  return f;
}

}  // namespace

std::string flag_of_field(const std::string& key) {
  for (const Field& f : fields())
    if (f.key == key) return f.flag;
  return key;
}

// The library names its field (voxel_size_mm); main maps it to the flag (--voxel-mm, flag_of_field).
void FuseConfig::validate() const {
  MethodConfig::validate();
  require(threads >= 0, "thread count must be >= 0", "--threads", "use 0 for all cores");
}

void add_fuse_flags(CLI::App& sub, FuseConfig& c) {
  sub.add_option_function<std::string>(
         "--method", [&c](const std::string& name) { c.method = fusion::fusion_method_from_string(name, "--method"); },
         "fusion method: " + fusion::fusion_method_names())
      ->default_str(fusion::to_string(c.method));
  sub.add_option("--voxel-mm", c.grid.voxel_size_mm, "voxel size, mm")->capture_default_str();
  sub.add_option("--block-size", c.grid.block_size, "voxels per block edge")->capture_default_str();
  sub.add_option("--truncation-mm", c.integration.truncation_mm, "truncation distance t, mm")->capture_default_str();
  sub.add_option("--depth-min-mm", c.integration.depth_min_mm, "ignore depths at or below, mm")->capture_default_str();
  sub.add_option("--depth-max-mm", c.integration.depth_max_mm, "ignore depths above, mm")->capture_default_str();
  sub.add_option_function<std::string>(
         "--sdf-distance",
         [&c](const std::string& name) { c.integration.distance = fusion::sdf_distance_from_string(name, "--sdf-distance"); },
         "projective (F = Z(u) - z, SPEC §6), incidence (F cos(theta) from the depth map's normals) or "
         "incidence-projective-band (F cos(theta), voxels skipped where F < -t)")
      ->default_str("projective");
  sub.add_option("--max-incidence-deg", c.integration.max_incidence_deg,
                 "incidence distances: cos(theta) is clamped at cos of this angle")
      ->capture_default_str();
  sub.add_option("--max-weight", c.tsdf.max_weight, "TSDF weight cap (0 = none)")->capture_default_str();
  sub.add_option("--weight-threshold", c.tsdf.weight_threshold, "W_thr of tsdf-wthr: min observations")->capture_default_str();
  sub.add_option("--kappa", c.psdf.kappa, "PSDF: Beta prior strength of a first observation")->capture_default_str();
  sub.add_option("--constant-tau-mm", c.psdf.constant_tau_mm, "psdf-const-tau: tau, mm")->capture_default_str();
  sub.add_option("--min-tau-mm", c.psdf.min_tau_mm,
                 "psdf, psdf-const-pi: floor on tau = sigma_p, mm (0 = none; docs/evaluation.md)")
      ->capture_default_str();
  sub.add_option("--sigma-threshold-mm", c.sigma_threshold_mm, "PSDF surface gate: sigma below, mm")->capture_default_str();
  sub.add_option("--inlier-threshold", c.inlier_threshold, "PSDF surface gate: a/(a+b) above")->capture_default_str();
  sub.add_option("--inlier-model", c.inlier_model, "PSDF: inlier model JSON (default: built-in)");
  sub.add_option("--max-memory-mb", c.grid.max_memory_mb,
                 "memory budget of the volume, MB (0 = none): a view that would exceed it stops fusion with an error")
      ->capture_default_str();
  sub.add_flag("--skip-views-over-budget", c.grid.skip_views_over_budget,
               "with --max-memory-mb: leave such a view out with a warning instead of stopping");
  sub.add_option("--views", c.views, "all | N (first N) | list such as 0,3,10-19,view_7")->capture_default_str();
  sub.add_option("--threads", c.threads, "worker threads (0 = all cores)")->capture_default_str();
}

std::set<std::string> apply_config_file(const std::filesystem::path& path, const CLI::App& sub, FuseConfig& config) {
  std::set<std::string> applied;
  // A folder or a missing file is refused naming the file (F7), before the parser reads it.
  const std::string text = io::read_file_bytes(path, "the --config file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("invalid JSON: ") + e.what(), path.string(), "fix the file's syntax");
  }
  require(j.is_object(), "the config must be a JSON object", path.string(), "write {\"voxel_size_mm\": 0.5, ...}");
  for (const auto& [key, value] : j.items()) {
    const auto& f = fields();
    const auto it = std::find_if(f.begin(), f.end(), [&](const Field& x) { return x.key == key; });
    std::string known;
    for (const Field& x : f) known += (known.empty() ? "" : ", ") + x.key;
    require(it != f.end(), "unknown key '" + key + "'", path.string(), "known keys: " + known);
    if (sub.count(it->flag) > 0) continue;  // the command line wins
    try {
      it->read(value, config);
      applied.insert(it->flag);
    } catch (const NotAnInteger& e) {
      throw Error("key '" + key + "' " + e.problem, path.string(),
                  "give a whole number, as " + it->flag + " takes (see binfuse fuse --help)");
    } catch (const nlohmann::json::exception&) {
      throw Error("key '" + key + "' has the wrong type", path.string(),
                  "give it the type of " + it->flag + " (see binfuse fuse --help)");
    }
  }
  return applied;
}

nlohmann::json to_json(const FuseConfig& config) {
  nlohmann::json j;
  for (const Field& f : fields()) j[f.key] = f.write(config);
  return j;
}

}  // namespace binfuse::cli
