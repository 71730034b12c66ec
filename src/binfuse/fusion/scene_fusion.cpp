#include "binfuse/fusion/scene_fusion.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <future>
#include <limits>
#include <optional>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/observation_cache.h"
#include "binfuse/fusion/volume_file.h"
#include "binfuse/fusion/volume_parameters.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::fusion {

PsdfConfig MethodConfig::psdf_config() const {
  PsdfConfig c;
  static_cast<PsdfParams&>(c) = psdf;
  c.variant = psdf_variant(method);
  c.truncation_mm = integration.truncation_mm;
  return c;
}

void validate_truncation_band(double truncation_mm, double voxel_size_mm) {
  const double band_voxels = truncation_mm / voxel_size_mm;
  // Thinner than a voxel: a voxel centre next to the surface is often more than t from it, so
  // neighbouring voxels rarely both hold a distance and the zero crossing is lost (F11). A ratio
  // of one made as 3 x 0.1 / 0.3 is one up to rounding.
  require(band_voxels >= 1.0 - 1e-9,
          fmt::format("the truncation {:g} mm is thinner than one voxel of {:g} mm ({:.2g} voxels): most voxels next "
                      "to the surface then get no distance and the mesh is full of holes",
                      truncation_mm, voxel_size_mm, band_voxels),
          "truncation_mm / voxel_size_mm",
          fmt::format("give a truncation of at least one voxel ({:g} mm here); the paper uses 3 voxels (1.5 mm with "
                      "0.5 mm voxels), {:g} mm here",
                      voxel_size_mm, 3.0 * voxel_size_mm));
  // A band hundreds of voxels deep (a voxel size given in metres, --voxel-mm 0.0005) makes every
  // pixel's ray touch that many voxels: a run that never ends or exhausts memory, not a result.
  require(band_voxels <= kMaxTruncationVoxels,
          fmt::format("the truncation band is {:.0f} voxels deep (a truncation of {} mm over voxels of {} mm); more than {:.0f} "
                      "makes every depth pixel update that many voxels",
                      band_voxels, truncation_mm, voxel_size_mm, kMaxTruncationVoxels),
          "voxel_size_mm", "give the voxel size in millimetres with a truncation of about 3 voxels (the paper: 0.5 mm "
                           "voxels, 1.5 mm truncation)");
}

void MethodConfig::validate() const {
  require(std::isfinite(sigma_threshold_mm) && sigma_threshold_mm > 0.0, "sigma threshold must be positive, mm",
          "sigma_threshold_mm", "use e.g. 0.5");
  require(inlier_threshold >= 0.0 && inlier_threshold < 1.0, "inlier threshold must be in [0, 1)",
          "inlier_threshold", "use e.g. 0.5");
  grid.validate();
  psdf.validate();
  integration.validate();
  validate_truncation_band(integration.truncation_mm, grid.voxel_size_mm);
  validate_max_incidence(integration.max_incidence_deg);
  require(std::isfinite(tsdf.max_weight) && tsdf.max_weight >= 0.0, "max weight must be >= 0 (0 = no cap)",
          "max_weight", "leave it at 0 for the plain running mean");
  require(std::isfinite(tsdf.weight_threshold) && tsdf.weight_threshold >= 1.0,
          "weight threshold W_thr must be >= 1", "weight_threshold", "the paper uses 3");
}

GatedMesh SceneFusion::extract_gated_mesh(const std::vector<SurfaceGate>&) const {
  throw Error("only a PSDF volume has sigma / inlier-probability surface gates", to_string(config_.method),
              "mesh a TSDF volume with extract_mesh (set_weight_gate chooses TSDF or W_thr)");
}

namespace {

template <typename Voxel>
SparseGrid<Voxel> start_grid(const std::filesystem::path& load, MethodConfig& config) {
  if (load.empty()) return SparseGrid<Voxel>(config.grid);
  VolumeHeader h;
  SparseGrid<Voxel> grid = load_volume<Voxel>(load, h);
  require(h.method == to_string(config.volume_method()),
          "the volume was fused with method '" + h.method + "', not '" + to_string(config.method) + "'", load.string(),
          "resume it with method " + h.method);
  config.grid.voxel_size_mm = h.voxel_size_mm;
  config.grid.block_size = h.block_size;
  config.integration.truncation_mm = h.truncation_mm;
  // The update settings it was fused with (a version-1 file records none: the config's stand, and
  // a save writes them as if every view had used them).
  if (h.parameters.empty())
    spdlog::warn("{} records no update settings (volume format 1): the views fused now use this run's (kappa, tau "
                 "floor, weight cap, SDF distance); give the ones it was fused with",
                 load.string());
  adopt_volume_parameters(h.parameters, load.string(), config.integration, config.tsdf, config.psdf);
  return grid;
}

template <typename Voxel, typename Surface>
class GridFusion : public SceneFusion {
 public:
  GridFusion(MethodConfig config, const std::filesystem::path& load) : SceneFusion(std::move(config)) {
    grid_.emplace(start_grid<Voxel>(load, config_));
  }
  Mesh extract_mesh() const override { return fusion::extract_mesh(*grid_, surface_); }
  size_t num_blocks() const override { return grid_->num_blocks(); }
  size_t num_voxels() const override { return grid_->num_voxels(); }
  void save_volume(const std::filesystem::path& path) const override {
    fusion::save_volume(path, *grid_, to_string(config_.volume_method()), config_.integration.truncation_mm,
                        volume_parameters(config_.method, config_.integration, config_.tsdf, config_.psdf));
  }
  BlockIndex block_index(size_t slot) const override { return grid_->block_indices()[slot]; }
  void observed_sdf(size_t slot, std::span<float> sdf_mm) const override {
    if (slot >= grid_->num_blocks() || sdf_mm.size() != grid_->voxels_per_block())
      throw Error("observed_sdf needs a block slot below num_blocks() and block_size^3 values", "observed_sdf",
                  "pass a span of block_size^3 floats");
    const Voxel* block = grid_->block(slot);
    for (size_t l = 0; l < sdf_mm.size(); ++l)
      sdf_mm[l] = surface_.usable(block[l]) ? surface_.sdf(block[l]) : std::numeric_limits<float>::quiet_NaN();
  }

 protected:
  std::optional<SparseGrid<Voxel>> grid_;
  Surface surface_{};
};

class TsdfFusion final : public GridFusion<TsdfVoxel, TsdfSurface> {
 public:
  TsdfFusion(const MethodConfig& config, const SceneFusionInputs& in)
      : GridFusion(config, in.load_volume), sequence_(*in.sequence), policy_(config_.tsdf) {
    surface_.min_weight =
        config_.method == FusionMethod::TsdfWthr ? static_cast<float>(config_.tsdf.weight_threshold) : 1.0f;
  }
  void set_surface_gate(double, double) override {
    throw Error("a TSDF volume has no sigma / inlier-probability gate", to_string(config_.method),
                "sweep the gate of a PSDF method (psdf, psdf-const-pi, psdf-const-tau)");
  }
  void set_weight_gate(double min_weight) override {
    require(std::isfinite(min_weight) && min_weight >= 1.0, "the weight gate must be >= 1", "weight_threshold",
            "use 1 (TSDF) or W_thr (TSDF w/ W_thr, the paper's 3)");
    surface_.min_weight = static_cast<float>(min_weight);
  }
  void prefetch(size_t view) override {
    if (allowed_threads() < 2) return;  // one thread: nothing runs beside the integration
    if (pending_.size() == 2) pending_.pop_front();  // waits for it; a hint, not a queue
    try {
      pending_.emplace_back(view, std::async(std::launch::async, [this, view] { return sequence_.load(view); }));
    } catch (const std::system_error&) {
      // No thread to be had: integrate(view) reads the frame itself.
    }
  }
  std::pair<std::string, size_t> integrate(size_t view) override {
    io::DepthFrame frame;
    if (!pending_.empty() && pending_.front().first == view) {
      std::future<io::DepthFrame> next = std::move(pending_.front().second);
      pending_.pop_front();
      frame = next.get();
    } else {
      pending_.clear();  // another order than hinted: read as without hints
      frame = sequence_.load(view);
    }
    const auto stats = fusion::integrate(*grid_, frame.depth_mm, sequence_.camera(), frame.T_world_camera,
                                         config_.integration, policy_);
    return {frame.name, stats.valid_pixels};
  }
  std::pair<std::string, size_t> integrate(const Observation& obs) override {
    const auto stats =
        fusion::integrate(*grid_, obs.depth_mm, obs.camera, obs.T_world_camera, config_.integration, policy_);
    return {obs.name, stats.valid_pixels};
  }

 private:
  const io::DepthSequence& sequence_;
  TsdfPolicy policy_;
  std::deque<std::pair<size_t, std::future<io::DepthFrame>>> pending_;  // prefetch(): frames being read
};

class PsdfFusion final : public GridFusion<PsdfVoxel, PsdfSurface> {
 public:
  PsdfFusion(const MethodConfig& config, const SceneFusionInputs& in)
      : GridFusion(config, in.load_volume),
        scene_(*in.robi),
        model_(config_.inlier_model.empty() ? stereo::InlierModel::builtin_default()
                                            : stereo::InlierModel::load(config_.inlier_model)) {
    psdf_ = config_.psdf_config();
    surface_ = PsdfSurface{static_cast<float>(config_.sigma_threshold_mm), static_cast<float>(config_.inlier_threshold)};
    if (!in.observation_cache.empty()) cache_.emplace(in.observation_cache);
  }
  void set_surface_gate(double sigma_threshold_mm, double inlier_threshold) override {
    config_.sigma_threshold_mm = sigma_threshold_mm;
    config_.inlier_threshold = inlier_threshold;
    config_.validate();
    surface_ = PsdfSurface{static_cast<float>(sigma_threshold_mm), static_cast<float>(inlier_threshold)};
  }
  GatedMesh extract_gated_mesh(const std::vector<SurfaceGate>& gates) const override {
    return fusion::extract_gated_mesh(*grid_, gates);
  }
  void set_weight_gate(double) override {
    throw Error("a PSDF volume has no weight gate", to_string(config_.method),
                "set the sigma / inlier-probability gate of a PSDF method instead");
  }
  std::pair<std::string, size_t> integrate(size_t view) override {
    return integrate(cache_ ? cache_->get(scene_, view, model_) : build_observation(scene_, view, model_));
  }
  std::pair<std::string, size_t> integrate(const Observation& obs) override {
    obs.validate(obs.name.empty() ? to_string(config_.method) : obs.name);
    const PsdfPolicy policy(psdf_, obs.sigma_mm, obs.inlier_probability);
    const auto stats = fusion::integrate(*grid_, obs.depth_mm, obs.camera, obs.T_world_camera, config_.integration, policy);
    return {obs.name, stats.valid_pixels};
  }

 private:
  const io::RobiScene& scene_;
  stereo::InlierModel model_;
  PsdfConfig psdf_;
  std::optional<ObservationCache> cache_;
};

}  // namespace

std::unique_ptr<SceneFusion> make_scene_fusion(const MethodConfig& config, const SceneFusionInputs& inputs) {
  config.validate();
  require(inputs.sequence != nullptr, "no depth input given", "scene fusion", "open the input with open_depth_sequence");
  if (!config.is_psdf()) return std::make_unique<TsdfFusion>(config, inputs);
  require(inputs.robi != nullptr, "the PSDF needs a ROBI scene with stereo pattern pairs", inputs.sequence->description(),
          "give a ROBI scene folder (.../<Object>/Scene_<n>) or use method tsdf for depth-only input");
  return std::make_unique<PsdfFusion>(config, inputs);
}

}  // namespace binfuse::fusion
