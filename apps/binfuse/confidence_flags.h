// The flags of the photometric confidence (SPEC §3), shared by `binfuse confidence` and
// `binfuse train-inlier-model`.
#pragma once

#include <CLI/CLI.hpp>

#include "binfuse/stereo/confidence.h"

namespace binfuse::cli {

// --window, --sigma, --shift-margin onto the config.
void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config);

}  // namespace binfuse::cli
