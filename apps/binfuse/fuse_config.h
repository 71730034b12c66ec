// Configuration of `binfuse fuse`: the library's config structs, mapped 1:1 onto command-line
// flags and onto the keys of an optional --config JSON file (flags given on the command line win).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/sparse_grid.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::cli {

struct FuseConfig {
  std::string method = "tsdf";            // tsdf | tsdf-wthr | psdf | psdf-const-pi | psdf-const-tau
  fusion::GridConfig grid;                // voxel_size_mm, block_size
  fusion::IntegrationConfig integration;  // truncation_mm, depth_min_mm, depth_max_mm
  fusion::TsdfConfig tsdf;                // max_weight, weight_threshold
  fusion::PsdfConfig psdf;                // kappa, constant_tau_mm (truncation comes from integration)
  // Surface gate of the PSDF (SPEC §8). Provisional defaults until the training-split sweep.
  double sigma_threshold_mm = 0.5;
  double inlier_threshold = 0.5;
  std::string inlier_model;               // JSON from train-inlier-model; empty = the built-in model
  std::string views = "all";              // all | N | list (0,3,10-19,view_7)
  int threads = 0;                        // 0 = all cores

  void validate() const;
};

// Adds the flags of every FuseConfig field to `sub`, bound to `config`.
void add_fuse_flags(CLI::App& sub, FuseConfig& config);
// For every field whose flag was not given on the command line, takes the value from the JSON
// file. Unknown keys and wrong types are errors naming the file and key.
void apply_config_file(const std::filesystem::path& path, const CLI::App& sub, FuseConfig& config);
nlohmann::json to_json(const FuseConfig& config);

}  // namespace binfuse::cli
