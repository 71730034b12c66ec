// binfuse fuse: fuses the depth maps of a ROBI scene or a frame manifest into a mesh with TSDF
// (SPEC §6) or, on ROBI scenes with stereo pattern pairs, with the PSDF of the paper (SPEC §7),
// then meshes the volume with the method's surface gate (SPEC §8).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <fmt/format.h>
#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/observation.h"
#include "binfuse/fusion/observation_cache.h"
#include "binfuse/fusion/volume_file.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/ply.h"
#include "command.h"
#include "fuse_config.h"
#include "progress.h"
#include "view_selection.h"

namespace binfuse::cli {
namespace {

struct FuseArgs {
  std::string input;
  std::string out;
  std::string config_file;
  std::string camera_dir;
  std::string data_root;
  std::string snapshots;
  std::string save_volume;
  std::string load_volume;
  std::string observation_cache;
  FuseConfig config;
};

// --load-volume / --save-volume: the grid starts from a saved volume (its voxel size, block size
// and truncation win unless a flag asks for a different value, which is an error) and is saved
// after fusion.
struct VolumeFiles {
  std::string load, save;
  bool voxel_flag = false, block_flag = false, truncation_flag = false;
};

// TSDF and TSDF w/ W_thr share the volume; so do the three PSDF variants' voxels, but their
// update rules differ, so a PSDF volume is only resumed with the method that made it.
std::string volume_method(const std::string& method) { return method == "tsdf-wthr" ? "tsdf" : method; }

template <typename Voxel>
fusion::SparseGrid<Voxel> start_grid(const VolumeFiles& files, FuseConfig& config) {
  if (files.load.empty()) return fusion::SparseGrid<Voxel>(config.grid);
  fusion::VolumeHeader h;
  fusion::SparseGrid<Voxel> grid = fusion::load_volume<Voxel>(files.load, h);
  require(h.method == volume_method(config.method),
          "the volume was fused with method '" + h.method + "', not '" + config.method + "'", files.load,
          "resume it with --method " + h.method);
  auto adopt = [&](auto& value, auto from_file, bool flag_given, const std::string& flag) {
    require(!flag_given || value == from_file,
            flag + " differs from the loaded volume's value " + fmt::format("{}", from_file), files.load,
            "leave " + flag + " out when resuming a volume");
    value = from_file;
  };
  adopt(config.grid.voxel_size_mm, h.voxel_size_mm, files.voxel_flag, "--voxel-mm");
  adopt(config.grid.block_size, h.block_size, files.block_flag, "--block-size");
  adopt(config.integration.truncation_mm, h.truncation_mm, files.truncation_flag, "--truncation-mm");
  return grid;
}

template <typename Voxel>
void finish_grid(const VolumeFiles& files, const fusion::SparseGrid<Voxel>& grid, const FuseConfig& config) {
  if (!files.save.empty())
    fusion::save_volume(files.save, grid, volume_method(config.method), config.integration.truncation_mm);
}

struct FuseResult {
  Mesh mesh;
  size_t blocks = 0;
  size_t voxels = 0;
  size_t empty_views = 0;
  std::vector<std::filesystem::path> snapshots;
};

// Snapshot k of `out` mesh.ply: mesh_views<k>.ply beside it.
std::filesystem::path snapshot_path(const std::filesystem::path& out, size_t views) {
  return out.parent_path() / (out.stem().string() + "_views" + std::to_string(views) + ".ply");
}

// The view loop shared by every method: integrate(v) fuses view v and returns (name, valid
// pixels); after the view counts listed in `snapshots` the surface is meshed and written.
template <typename Voxel, typename Surface, typename Integrate>
FuseResult fuse_views(fusion::SparseGrid<Voxel>& grid, const std::vector<size_t>& views, const Surface& surface,
                      const std::vector<size_t>& snapshots, const std::filesystem::path& out, Integrate integrate) {
  FuseResult result;
  Progress progress("fusing", views.size());
  for (size_t k = 0; k < views.size(); ++k) {
    const auto [name, valid_pixels] = integrate(views[k]);
    if (valid_pixels == 0) ++result.empty_views;
    progress.step(name);
    if (std::find(snapshots.begin(), snapshots.end(), k + 1) != snapshots.end() && k + 1 < views.size()) {
      result.snapshots.push_back(snapshot_path(out, k + 1));
      io::write_ply(result.snapshots.back(), fusion::extract_mesh(grid, surface));
    }
  }
  progress.done();
  result.mesh = fusion::extract_mesh(grid, surface);
  result.blocks = grid.num_blocks();
  result.voxels = grid.num_voxels();
  return result;
}

FuseResult fuse_tsdf(const io::DepthSequence& sequence, const std::vector<size_t>& views, FuseConfig config,
                     const std::vector<size_t>& snapshots, const std::filesystem::path& out, const VolumeFiles& files) {
  auto grid = start_grid<fusion::TsdfVoxel>(files, config);
  const fusion::TsdfPolicy policy(config.tsdf);
  const float min_weight = config.method == "tsdf-wthr" ? static_cast<float>(config.tsdf.weight_threshold) : 1.0f;
  FuseResult r = fuse_views(grid, views, fusion::TsdfSurface{min_weight}, snapshots, out, [&](size_t v) {
    const io::DepthFrame frame = sequence.load(v);
    const auto stats = fusion::integrate(grid, frame.depth_mm, sequence.camera(), frame.T_world_camera,
                                         config.integration, policy);
    return std::pair<std::string, size_t>(frame.name, stats.valid_pixels);
  });
  finish_grid(files, grid, config);
  return r;
}

FuseResult fuse_psdf(const std::string& input, const io::RobiReadOptions& robi, const std::vector<size_t>& views,
                     FuseConfig config, const std::vector<size_t>& snapshots, const std::filesystem::path& out,
                     const VolumeFiles& files, const std::string& cache_dir) {
  require(io::looks_like_robi_scene(input), "the PSDF needs a ROBI scene with stereo pattern pairs", input,
          "give a ROBI scene folder (.../<Object>/Scene_<n>) or use --method tsdf for depth-only input");
  const io::RobiScene scene = io::read_robi_scene(input, robi);
  auto grid = start_grid<fusion::PsdfVoxel>(files, config);
  const stereo::InlierModel model =
      config.inlier_model.empty() ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(config.inlier_model);
  fusion::PsdfConfig psdf = config.psdf;
  psdf.variant = fusion::parse_psdf_variant(config.method);
  psdf.truncation_mm = config.integration.truncation_mm;
  const fusion::PsdfSurface surface{static_cast<float>(config.sigma_threshold_mm),
                                    static_cast<float>(config.inlier_threshold)};
  std::optional<fusion::ObservationCache> cache;
  if (!cache_dir.empty()) cache.emplace(cache_dir);
  FuseResult r = fuse_views(grid, views, surface, snapshots, out, [&](size_t v) {
    const fusion::Observation obs = cache ? cache->get(scene, v, model) : fusion::build_observation(scene, v, model);
    const fusion::PsdfPolicy policy(psdf, obs.sigma_mm, obs.inlier_probability);
    const auto stats = fusion::integrate(grid, obs.depth_mm, obs.camera, obs.T_world_camera, config.integration, policy);
    return std::pair<std::string, size_t>(obs.name, stats.valid_pixels);
  });
  finish_grid(files, grid, config);
  return r;
}

// "--snapshots 10,30,88": view counts after which a mesh is written.
std::vector<size_t> parse_snapshots(const std::string& spec) {
  std::vector<size_t> counts;
  size_t start = 0;
  while (start < spec.size()) {
    const size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string item = spec.substr(start, comma - start);
    start = comma + 1;
    size_t value = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    require(ec == std::errc() && ptr == item.data() + item.size() && value > 0,
            "'" + item + "' is not a positive view count", "--snapshots " + spec, "write counts such as 10,30,88");
    counts.push_back(value);
  }
  return counts;
}

void run_fuse(const CLI::App& sub, FuseArgs& args) {
  if (!args.config_file.empty()) apply_config_file(args.config_file, sub, args.config);
  const FuseConfig& config = args.config;
  config.validate();
  require(!args.out.empty(), "no output file given", "--out", "give --out mesh.ply");
  const std::filesystem::path out(args.out);
  require(out.extension() == ".ply", "the output must be a .ply file", "--out " + args.out, "name it mesh.ply");
  require(!out.has_parent_path() || std::filesystem::is_directory(out.parent_path()),
          "the output folder does not exist", "--out " + args.out, "create the folder first");

  io::RobiReadOptions robi;
  if (!args.camera_dir.empty()) robi.camera_dir = args.camera_dir;
  std::optional<std::filesystem::path> data_root;
  if (!args.data_root.empty()) data_root = args.data_root;
  const auto sequence = io::open_depth_sequence(args.input, robi, data_root);
  std::vector<std::string> names;
  for (size_t i = 0; i < sequence->size(); ++i) names.push_back(std::to_string(i));
  const std::vector<size_t> views = select_views(config.views, names);

  ThreadLimit threads(config.threads);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<size_t> snapshots = parse_snapshots(args.snapshots);
  VolumeFiles files{args.load_volume, args.save_volume, sub.count("--voxel-mm") > 0, sub.count("--block-size") > 0,
                    sub.count("--truncation-mm") > 0};
  const FuseResult r = config.method.rfind("tsdf", 0) == 0
                           ? fuse_tsdf(*sequence, views, config, snapshots, out, files)
                           : fuse_psdf(args.input, robi, views, config, snapshots, out, files, args.observation_cache);
  io::write_ply(out, r.mesh);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.empty_views > 0)
    std::cerr << "warning: " << r.empty_views << " of " << views.size() << " views had no valid depth\n";
  std::cout << fmt::format("{}: {} views, {} blocks, {} voxels, {} vertices, {} triangles, {:.2f} s -> {}\n",
                           config.method, views.size(), r.blocks, r.voxels, r.mesh.num_vertices(),
                           r.mesh.num_triangles(), seconds, out.string());
  for (const auto& path : r.snapshots) std::cout << "snapshot -> " << path.string() << "\n";
}

const RegisterCommand reg("fuse", [](CLI::App& app) {
  auto args = std::make_shared<FuseArgs>();
  CLI::App* sub = app.add_subcommand("fuse", "fuse depth maps (ROBI scene folder or manifest.json) into a mesh");
  sub->add_option("input", args->input, "ROBI scene folder (.../<Object>/Scene_<n>) or frame manifest .json")->required();
  sub->add_option("--out", args->out, "output mesh (.ply, binary)")->required();
  sub->add_option("--config", args->config_file, "JSON file with the same keys as the flags (flags win)");
  sub->add_option("--camera-dir", args->camera_dir, "folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml when <root>/cam has none");
  sub->add_option("--data-root", args->data_root, "root folder for a manifest's relative paths");
  sub->add_option("--snapshots", args->snapshots, "also mesh after these view counts, e.g. 10,30,88 (mesh_views10.ply ...)");
  sub->add_option("--save-volume", args->save_volume, "also save the fused volume (versioned, checksummed)");
  sub->add_option("--load-volume", args->load_volume, "start from a saved volume and fuse the views into it");
  sub->add_option("--observation-cache", args->observation_cache,
                  "PSDF: keep each view's confidence / pi / sigma maps in this folder and reuse them");
  add_fuse_flags(*sub, args->config);
  sub->callback([sub, args] { run_fuse(*sub, *args); });
});

}  // namespace
}  // namespace binfuse::cli
