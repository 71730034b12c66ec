// Band-observation study (issue 13 item 5, docs/evaluation.md "Why the PSDF's band error is above
// TSDF's"): fuses one ROBI scene view by view into a PSDF and a TSDF volume, as bench-recon's paper
// preset does, and records, for the voxels within one voxel of the true surface in a sample of the
// blocks, every observation the integration engine hands the PSDF policy: the view, the signed
// distance F (after incidence scaling and clamping), tau^2 and pi as PsdfPolicy uses them, the
// incidence cosine, and the raw and exact depth of the pixel. The voxels' final PSDF and TSDF
// states and exact signed distances go beside them, so that scripts/band_observation_study.py can
// replay the update and split the band error into its sources. Not a benchmark and not a test.
//
//   study_band_observations <scene> <out-dir> [--stride K] [--kappa X] [--min-tau-mm X]
//                           [--inlier-model F] [--views N]
//                           [--sdf-distance projective|incidence|incidence-projective-band]
//
// Writes <out-dir>/voxels.f32 (rows of kVoxelFields floats), observations.f32 (rows of
// kObservationFields floats) and header.json (field names, counts, configuration).
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/eval/convergence.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/fusion/incidence.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/method.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/robi.h"
#include "binfuse/sim/sim_writer.h"
#include "binfuse/stereo/inlier_model.h"

namespace fs = std::filesystem;
using namespace binfuse;

namespace {

// A recorded voxel: 0 = not recorded, else 1 + its row in the voxel table.
struct RecorderVoxel {
  uint32_t id = 0;
};

// Allocates the blocks only (the recorder's ids are assigned between this pass and the next).
struct AllocateOnly {
  using Voxel = RecorderVoxel;
  void update(Voxel&, float, size_t) const {}
};

constexpr size_t kObservationFields = 8;  // id, view, F, tau2, pi, cosine, raw depth, exact depth
constexpr size_t kVoxelFields = 15;

struct RecordObservations {
  using Voxel = RecorderVoxel;
  const fusion::PsdfPolicy* policy = nullptr;  // the view's policy: tau^2 and pi as the PSDF used them
  const float* cosine = nullptr;  // null for the projective distance
  const float* depth = nullptr;
  const float* exact = nullptr;   // null without Sim/ exact depth
  float view = 0.0f;
  tbb::enumerable_thread_specific<std::vector<float>>* out = nullptr;
  void update(Voxel& v, float sdf_mm, size_t pixel) const {
    if (v.id == 0) return;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto& rows = out->local();
    rows.insert(rows.end(), {static_cast<float>(v.id - 1), view, sdf_mm, policy->pixel_tau2(pixel),
                             policy->pixel_pi(pixel), cosine != nullptr ? cosine[pixel] : 1.0f, depth[pixel],
                             exact != nullptr ? exact[pixel] : nan});
  }
};

std::string arg_value(int& i, int argc, char** argv) {
  require(i + 1 < argc, std::string("missing value after ") + argv[i], "study_band_observations",
          "see the usage at the top of bench/band_observation_study.cpp");
  return argv[++i];
}

int run(int argc, char** argv) {
  require(argc >= 3, "usage: study_band_observations <scene> <out-dir> [options]", "study_band_observations",
          "see the top of bench/band_observation_study.cpp");
  const fs::path scene_dir = argv[1], out_dir = argv[2];
  int stride = 4;
  double kappa = 5.0, min_tau_mm = 0.0;
  std::string inlier_model, distance = "incidence";
  size_t max_views = 0;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--stride") stride = std::stoi(arg_value(i, argc, argv));
    else if (a == "--kappa") kappa = std::stod(arg_value(i, argc, argv));
    else if (a == "--min-tau-mm") min_tau_mm = std::stod(arg_value(i, argc, argv));
    else if (a == "--inlier-model") inlier_model = arg_value(i, argc, argv);
    else if (a == "--sdf-distance") distance = arg_value(i, argc, argv);
    else if (a == "--views") max_views = std::stoul(arg_value(i, argc, argv));
    else throw Error("unknown option '" + a + "'", "study_band_observations", "see the usage at the top of the file");
  }
  require(stride >= 1, "the block stride must be >= 1", "--stride", "use 1 (every block) or e.g. 4");

  const io::RobiScene scene = io::read_robi_scene(scene_dir);
  std::vector<size_t> views(max_views > 0 ? std::min(max_views, scene.views.size()) : scene.views.size());
  for (size_t k = 0; k < views.size(); ++k) views[k] = k;
  const eval::TruthSurface truth = eval::load_truth(scene, views, eval::TruthConfig{});
  const stereo::InlierModel model =
      inlier_model.empty() ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(inlier_model);

  fusion::GridConfig grid_config;  // 0.5 mm voxels, 8^3 blocks: the paper preset's
  fusion::IntegrationConfig integration;
  integration.truncation_mm = 1.5;
  integration.distance = fusion::sdf_distance_from_string(distance, "--sdf-distance");
  fusion::PsdfConfig psdf;
  psdf.kappa = kappa;
  psdf.min_tau_mm = min_tau_mm;
  psdf.truncation_mm = integration.truncation_mm;
  psdf.validate();
  const fusion::PsdfUpdateConstants constants(psdf);
  const float band = static_cast<float>(grid_config.voxel_size_mm);

  fusion::SparseGrid<fusion::PsdfVoxel> psdf_grid(grid_config);
  fusion::SparseGrid<fusion::TsdfVoxel> tsdf_grid(grid_config);
  fusion::SparseGrid<RecorderVoxel> recorder(grid_config);
  const fusion::TsdfPolicy tsdf_policy{};
  std::vector<float> voxels;  // kVoxelFields per recorded voxel; the states are filled at the end
  std::vector<fusion::VoxelIndex> voxel_index;
  tbb::enumerable_thread_specific<std::vector<float>> rows;
  const int bs = grid_config.block_size;
  const size_t per_block = static_cast<size_t>(bs) * static_cast<size_t>(bs) * static_cast<size_t>(bs);
  const eval::ExactVoxelDistances exact(
      [&truth, band](const Eigen::Vector3f& p) { return truth.surface->signed_distance(p, 2 * band); }, grid_config);

  for (size_t k = 0; k < views.size(); ++k) {
    const fusion::Observation obs = fusion::build_observation(scene, views[k], model);
    const fusion::PsdfPolicy policy(psdf, obs.sigma_mm, obs.inlier_probability);
    fusion::integrate(psdf_grid, obs.depth_mm, obs.camera, obs.T_world_camera, integration, policy);
    fusion::integrate(tsdf_grid, obs.depth_mm, obs.camera, obs.T_world_camera, integration, tsdf_policy);
    // New recorder blocks: ids for the band voxels of every stride-th block (by key hash).
    const size_t before = recorder.num_blocks();
    fusion::integrate(recorder, obs.depth_mm, obs.camera, obs.T_world_camera, integration, AllocateOnly{});
    std::vector<size_t> sampled;
    for (size_t slot = before; slot < recorder.num_blocks(); ++slot) {
      const uint64_t mixed = (fusion::pack_block_index(recorder.block_indices()[slot]) * 0x9E3779B97F4A7C15ull) >> 32;
      if (mixed % static_cast<uint64_t>(stride) == 0) sampled.push_back(slot);
    }
    // Exact distances of the sampled blocks' voxels, as the convergence curve computes them
    // (eval::ExactVoxelDistances: the same centres, an undefined distance outside every band).
    std::vector<float> exact_sdf(sampled.size() * per_block);
    tbb::parallel_for(size_t{0}, sampled.size(), [&](size_t i) {
      const fusion::BlockIndex b = recorder.block_indices()[sampled[i]];
      for (size_t local = 0; local < per_block; ++local) exact_sdf[i * per_block + local] = exact.compute(b, local);
    });
    for (size_t i = 0; i < sampled.size(); ++i) {
      const fusion::BlockIndex b = recorder.block_indices()[sampled[i]];
      RecorderVoxel* block = recorder.block(sampled[i]);
      for (int z = 0; z < bs; ++z)
        for (int y = 0; y < bs; ++y)
          for (int x = 0; x < bs; ++x) {
            const size_t local = recorder.local_index(x, y, z);
            const float d = exact_sdf[i * per_block + local];
            if (!(std::abs(d) <= band)) continue;
            const fusion::VoxelIndex v = b * bs + fusion::VoxelIndex(x, y, z);
            const Eigen::Vector3f c = recorder.voxel_centre(v);
            // Ids travel as float32 in the output: exact up to 2^24.
            require(voxel_index.size() + 1 < (size_t{1} << 24), "more than 2^24 band voxels to record",
                    "--stride", "record fewer blocks (a larger stride)");
            block[local].id = static_cast<uint32_t>(voxel_index.size() + 1);
            voxel_index.push_back(v);
            voxels.insert(voxels.end(), {c.x(), c.y(), c.z(), d});
            voxels.resize(voxels.size() + kVoxelFields - 4, std::numeric_limits<float>::quiet_NaN());
          }
    }
    const FloatImage cosine = integration.distance != fusion::SdfDistance::projective
                                  ? fusion::incidence_cosine(obs.depth_mm, obs.camera, integration.max_incidence_deg)
                                  : FloatImage();
    DepthImage exact_depth;
    if (fs::exists(scene.scene_dir / "Sim"))
      exact_depth = sim::read_sim_exact_depth(scene.scene_dir, scene.views[views[k]].name, scene.rig.depth_unit_mm);
    RecordObservations record;
    record.policy = &policy;
    record.cosine = cosine.empty() ? nullptr : cosine.ptr<float>(0);
    record.depth = obs.depth_mm.ptr<float>(0);
    record.exact = exact_depth.empty() ? nullptr : exact_depth.ptr<float>(0);
    record.view = static_cast<float>(k);
    record.out = &rows;
    fusion::integrate(recorder, obs.depth_mm, obs.camera, obs.T_world_camera, integration, record);
    std::cerr << fmt::format("view {}/{}: {} recorded voxels, {} blocks\n", k + 1, views.size(), voxel_index.size(),
                             psdf_grid.num_blocks());
  }
  // Final states: PSDF mu, sigma2, a, b, count; TSDF sdf, weight; the voxel index.
  for (size_t i = 0; i < voxel_index.size(); ++i) {
    float* row = &voxels[i * kVoxelFields + 4];
    if (const fusion::PsdfVoxel* p = psdf_grid.find_voxel(voxel_index[i]))
      row[0] = p->mu, row[1] = p->sigma2, row[2] = p->a, row[3] = p->b, row[4] = static_cast<float>(p->count);
    if (const fusion::TsdfVoxel* t = tsdf_grid.find_voxel(voxel_index[i])) row[5] = t->sdf, row[6] = t->weight;
    row[7] = static_cast<float>(voxel_index[i].x());
    row[8] = static_cast<float>(voxel_index[i].y());
    row[9] = static_cast<float>(voxel_index[i].z());
    row[10] = 0.0f;
  }
  fs::create_directories(out_dir);
  std::ofstream vf(out_dir / "voxels.f32", std::ios::binary);
  vf.write(reinterpret_cast<const char*>(voxels.data()), static_cast<std::streamsize>(voxels.size() * sizeof(float)));
  std::ofstream of(out_dir / "observations.f32", std::ios::binary);
  size_t observations = 0;
  for (const auto& r : rows) {
    of.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size() * sizeof(float)));
    observations += r.size() / kObservationFields;
  }
  const nlohmann::json header = {
      {"scene", scene_dir.string()},
      {"views", views.size()},
      {"voxels", voxel_index.size()},
      {"observations", observations},
      {"block_stride", stride},
      {"band_mm", band},
      {"voxel_mm", grid_config.voxel_size_mm},
      {"truncation_mm", integration.truncation_mm},
      {"distance", distance},
      {"max_incidence_deg", integration.max_incidence_deg},
      {"kappa", kappa},
      {"min_tau_mm", min_tau_mm},
      {"var_floor", constants.var_floor},
      {"pi_clamp", psdf.pi_clamp},
      {"uniform", constants.uniform},
      {"inlier_model", inlier_model.empty() ? "built-in" : inlier_model},
      {"voxel_fields", {"x", "y", "z", "exact_sdf", "psdf_mu", "psdf_sigma2", "psdf_a", "psdf_b", "psdf_count",
                        "tsdf_sdf", "tsdf_weight", "ix", "iy", "iz", "reserved"}},
      {"observation_fields", {"voxel", "view", "F", "tau2", "pi", "cosine", "depth", "exact_depth"}}};
  std::ofstream(out_dir / "header.json") << header.dump(2) << "\n";
  std::cerr << fmt::format("{} voxels, {} observations -> {}\n", voxel_index.size(), observations, out_dir.string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
