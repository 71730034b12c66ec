// One scene fused with one method, a view at a time (the library side of `binfuse fuse`, used by
// `binfuse eval` and the reconstruction benchmark as well). Hides the voxel type: TSDF and TSDF w/
// W_thr share the TSDF grid (SPEC §6), the three PSDF variants the PSDF grid (SPEC §7); the
// surface gate of the method (SPEC §8) is applied when meshing.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include "binfuse/core/mesh.h"
#include "binfuse/fusion/gated_mesh.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/method.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/sparse_grid.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/robi.h"

namespace binfuse::fusion {

// validate() refuses a truncation band deeper than this many voxels (SPEC §6 uses 3).
inline constexpr double kMaxTruncationVoxels = 100.0;

// Refuses a truncation that is not between one voxel and kMaxTruncationVoxels voxels deep. Below
// one voxel most voxels next to the surface lie outside [-t, t] of every ray, so the zero crossing
// is missing between neighbours and the mesh is full of holes (F11: 2 mm with 20 mm voxels gave 949
// triangles instead of 28,321); a band hundreds of voxels deep makes every depth pixel update that
// many voxels. Throws binfuse::Error naming "truncation_mm / voxel_size_mm" (too thin) or
// "voxel_size_mm" (too deep). Both values must be positive (GridConfig / IntegrationConfig::validate).
void validate_truncation_band(double truncation_mm, double voxel_size_mm);

// Everything that defines a fusion result (the flags of `binfuse fuse` but --views and --threads).
struct MethodConfig {
  FusionMethod method = FusionMethod::Tsdf;  // names and labels: fusion/method.h
  GridConfig grid;               // voxel_size_mm, block_size
  IntegrationConfig integration; // truncation_mm, depth_min_mm, depth_max_mm
  TsdfConfig tsdf;               // max_weight, weight_threshold
  PsdfParams psdf;               // kappa (default 10, SPEC §7), constant_tau_mm, ...
  // Surface gate of the PSDF (SPEC §8), chosen on the train split: pi_thr 0.3 from {0.3, 0.5, 0.7}
  // (the parameter that matters: completeness 47 / 23 / 8 %); sigma_thr moved completeness by
  // under 2 points over 0.75-2 mm at 1.5 mm voxels, so it stays at one default voxel (0.5 mm).
  double sigma_threshold_mm = 0.5;
  double inlier_threshold = 0.3;
  std::string inlier_model;      // JSON from train-inlier-model; empty = the built-in model

  bool is_psdf() const { return fusion::is_psdf(method); }
  // The method a saved volume records: tsdf-wthr shares the TSDF volume.
  FusionMethod volume_method() const { return fusion::volume_method(method); }
  // The PSDF policy's configuration: `psdf` with the method's variant and the integration's
  // truncation. Throws binfuse::Error for a TSDF method.
  PsdfConfig psdf_config() const;
  // Throws binfuse::Error naming the field (sigma_threshold_mm, ...) for an unusable value,
  // validate_truncation_band included.
  void validate() const;
};

class SceneFusion {
 public:
  virtual ~SceneFusion() = default;
  // Integrates input view `view`; returns its name and number of valid depth pixels.
  virtual std::pair<std::string, size_t> integrate(size_t view) = 0;
  // Integrates a ready observation (TSDF: depth, camera and pose; PSDF also sigma and inlier
  // probability, which the caller computed once for every volume that fuses the view).
  virtual std::pair<std::string, size_t> integrate(const Observation& observation) = 0;
  // A hint that integrate(view) comes soon: a fusion that reads its own views may start reading
  // this one in the background while the current view is integrated (TSDF: the depth frame, on a
  // thread of its own beside oneTBB's, at most two hints kept; nothing with a thread limit of 1,
  // or when no thread can be started). No effect on the result; an error of that read is thrown
  // by integrate(view), as without the hint.
  virtual void prefetch(size_t /*view*/) {}
  virtual Mesh extract_mesh() const = 0;
  // PSDF methods: changes the surface gate of SPEC §8 for later extract_mesh() calls (a threshold
  // sweep meshes one fused volume many times). TSDF methods: binfuse::Error.
  virtual void set_surface_gate(double sigma_threshold_mm, double inlier_threshold) = 0;
  // TSDF methods: meshes (and observed_sdf) use voxels observed at least min_weight times (1:
  // TSDF, W_thr: TSDF w/ W_thr), so one fused volume gives both surfaces. PSDF: binfuse::Error.
  virtual void set_weight_gate(double min_weight) = 0;
  // PSDF methods: the volume meshed once for many surface gates, each vertex marked with the gates
  // that keep it (gated_mesh.h; the train sweep's one meshing per kappa). TSDF: binfuse::Error.
  virtual GatedMesh extract_gated_mesh(const std::vector<SurfaceGate>& gates) const;
  virtual size_t num_blocks() const = 0;
  virtual size_t num_voxels() const = 0;
  virtual void save_volume(const std::filesystem::path& path) const = 0;
  // The observed voxels block by block, for readers that run in parallel (convergence, SPEC §9).
  // block_index(slot): the block's coordinates; its voxel (x, y, z) is global voxel
  // block * block_size + (x, y, z), local index (z * block_size + y) * block_size + x, centre
  // (v + 0.5) * voxel_size_mm. observed_sdf(slot, sdf_mm) writes the block's block_size^3 signed
  // distances (mm), NaN where the method's surface would not use the voxel (unobserved; for
  // tsdf-wthr, observed fewer than W_thr times). Both may be called concurrently; slots are
  // stable: blocks are only ever appended.
  virtual BlockIndex block_index(size_t slot) const = 0;
  virtual void observed_sdf(size_t slot, std::span<float> sdf_mm) const = 0;
  // The configuration in use (after a loaded volume's voxel size, block size, truncation and the
  // update settings it records: volume_parameters.h).
  const MethodConfig& config() const { return config_; }

 protected:
  explicit SceneFusion(MethodConfig config) : config_(std::move(config)) {}
  MethodConfig config_;
};

struct SceneFusionInputs {
  const io::DepthSequence* sequence = nullptr;  // depth frames (TSDF); required
  // The ROBI scene behind `sequence`; PSDF methods need it (stereo pattern pairs).
  const io::RobiScene* robi = nullptr;
  std::filesystem::path observation_cache;      // PSDF: per-view cache folder (empty: none)
  // Start from this saved volume (empty: an empty grid); its grid, truncation and recorded update
  // settings (volume_parameters.h) replace the config's, so that the fusion goes on as it began.
  std::filesystem::path load_volume;
};

// Throws binfuse::Error when a PSDF method has no ROBI scene, or the loaded volume was fused with
// another method (name the file).
std::unique_ptr<SceneFusion> make_scene_fusion(const MethodConfig& config, const SceneFusionInputs& inputs);

}  // namespace binfuse::fusion
