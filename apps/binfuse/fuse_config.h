// Configuration of `binfuse fuse`: the library's config structs, mapped 1:1 onto command-line
// flags and onto the keys of an optional --config JSON file (flags given on the command line win).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

#include "binfuse/fusion/scene_fusion.h"

namespace binfuse::cli {

// The library's fusion settings plus what only the command line chooses (views, threads).
struct FuseConfig : fusion::MethodConfig {
  std::string views = "all";              // all | N | list (0,3,10-19,view_7)
  int threads = 0;                        // 0 = all cores

  void validate() const;
};

// Adds the flags of every FuseConfig field to `sub`, bound to `config`.
void add_fuse_flags(CLI::App& sub, FuseConfig& config);

// The fields of the fusion flags that errors name and flag_of_field does not map, for the tables
// of the subcommands that take the fusion flags (RegisterCommand's field_flags): the depth range's
// check names both fields at once (F10), and so does the check of a truncation thinner than one
// voxel (fusion::validate_truncation_band, F11).
inline const std::pair<const std::string, std::string> kDepthRangeFieldFlags{"depth_min_mm / depth_max_mm",
                                                                            "--depth-min-mm / --depth-max-mm"};
inline const std::pair<const std::string, std::string> kTruncationBandFieldFlags{"truncation_mm / voxel_size_mm",
                                                                                "--truncation-mm / --voxel-mm"};

// The command-line flag of a library field named in an error (max_memory_mb -> --max-memory-mb);
// the key itself when no flag maps to it.
std::string flag_of_field(const std::string& key);
// For every field whose flag was not given on the command line, takes the value from the JSON
// file; returns the flags of the fields it set. Unknown keys and wrong types are errors naming the
// file and key.
std::set<std::string> apply_config_file(const std::filesystem::path& path, const CLI::App& sub, FuseConfig& config);
nlohmann::json to_json(const FuseConfig& config);

}  // namespace binfuse::cli
