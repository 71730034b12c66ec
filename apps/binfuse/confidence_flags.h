// The flags of the photometric confidence (SPEC §3), shared by `binfuse confidence` and
// `binfuse train-inlier-model`.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "binfuse/stereo/confidence.h"

namespace binfuse::cli {

// --window, --sigma, --shift-margin onto the config.
void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config);

// The library fields of those flags, which stereo::validate and the NCC checks name in their errors,
// mapped to the flags (F10), for RegisterCommand's field_flags.
std::map<std::string, std::string> confidence_field_flags(std::map<std::string, std::string> more = {});

}  // namespace binfuse::cli
