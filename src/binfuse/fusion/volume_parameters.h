// The update settings a saved volume records (volume_file.h, format version 2), so that fusing
// more views into it later goes on with the settings it was fused with instead of silently mixing
// two (a voxel's TSDF mean or PSDF posterior depends on every update's settings).
//
// Recorded per volume method, besides the grid and the truncation that the header holds:
//  - every method: sdf_distance; max_incidence_deg when the distance is not projective;
//  - TSDF volumes (tsdf, tsdf-wthr): max_weight;
//  - PSDF volumes: kappa, min_sigma_mm, pi_clamp; min_tau_mm (psdf, psdf-const-pi); constant_pi
//    (psdf-const-pi); constant_tau_mm (psdf-const-tau).
// The mesh gates (weight_threshold, sigma / inlier thresholds) and the depth range are not
// recorded: they may differ from view to view or from mesh to mesh without changing what a voxel
// holds. Values are text that reads back to the same double (shortest round-trip form).
#pragma once

#include <map>
#include <string>

#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/method.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {

using VolumeParameters = std::map<std::string, std::string>;

VolumeParameters volume_parameters(FusionMethod method, const IntegrationConfig& integration, const TsdfConfig& tsdf,
                                   const PsdfParams& psdf);

// Sets the recorded settings in the configs (the others are left as they are). The configs must be
// valid on entry (the caller validated them): after adoption they are validated again, and a
// failure is reported as the file's. Throws binfuse::Error naming `where` (the volume file) for a
// key this binfuse does not know, a value that does not parse or one the library would refuse.
void adopt_volume_parameters(const VolumeParameters& recorded, const std::string& where, IntegrationConfig& integration,
                             TsdfConfig& tsdf, PsdfParams& psdf);

}  // namespace binfuse::fusion
