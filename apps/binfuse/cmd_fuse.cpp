// binfuse fuse: fuses the depth maps of a ROBI scene or a frame manifest into a mesh with TSDF
// (SPEC §6) or, on ROBI scenes with stereo pattern pairs, with the PSDF of the paper (SPEC §7),
// then meshes the volume with the method's surface gate (SPEC §8).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <optional>
#include <set>
#include <spdlog/spdlog.h>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/fusion/fuse_views.h"
#include "binfuse/fusion/incidence.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/fusion/vertex_colours.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/number_list.h"
#include "binfuse/io/ply.h"
#include "binfuse/io/view_selection.h"
#include "command.h"
#include "fuse_config.h"
#include "progress.h"

namespace binfuse::cli {
namespace {

struct FuseArgs {
  std::string input;
  std::string out;
  std::string config_file;
  io::RobiReadOptions robi;
  std::optional<std::filesystem::path> data_root;
  std::string snapshots;
  std::string save_volume;
  std::string load_volume;
  std::string observation_cache;
  std::string colour_by;
  std::vector<float> colour_range;
  FuseConfig config;
};

// Snapshot k of `out` mesh.ply: mesh_views<k>.ply beside it.
std::filesystem::path snapshot_path(const std::filesystem::path& out, size_t views) {
  return out.parent_path() / (out.stem().string() + "_views" + std::to_string(views) + ".ply");
}

// A setting given together with --load-volume (as a flag, or by the --config file) must agree with
// the loaded volume's value.
struct ResumeCheck {
  const CLI::App& sub;
  const std::set<std::string>& from_config;  // flags whose value the --config file set
  const std::string& config_file;
  const std::string& volume;
  template <typename T>
  void operator()(const std::string& flag, T asked, T loaded) const {
    if (asked == loaded) return;
    require(sub.count(flag) == 0, flag + " differs from the loaded volume's value " + fmt::format("{}", loaded), volume,
            "leave " + flag + " out when resuming a volume");
    require(from_config.count(flag) == 0,
            flag + " (" + fmt::format("{}", asked) + ", set by the --config file " + config_file +
                ") differs from the loaded volume's value " + fmt::format("{}", loaded),
            volume, "leave its key out of the --config file when resuming a volume");
  }
};

// --colour-by ATTR: <out stem>_<ATTR>.ply with the attribute as turbo vertex colours (Fig. 10).
void write_coloured(const std::filesystem::path& out, const Mesh& mesh, const std::string& attribute,
                    const std::vector<float>& range, const FuseConfig& config) {
  std::optional<std::pair<float, float>> lo_hi;
  if (!range.empty()) lo_hi = std::pair(range[0], range[1]);  // checked by check_colour_range before the work
  const fusion::AttributeColours c =
      fusion::colour_by_attribute(mesh, attribute, config.sigma_threshold_mm, lo_hi, "--colour-by " + attribute);
  io::PlyWriteOptions options;
  options.vertex_colours = &c.colours;
  const auto path = out.parent_path() / (out.stem().string() + "_" + attribute + ".ply");
  io::write_ply(path, mesh, options);
  std::cout << fmt::format("coloured by {} over [{}, {}] -> {}\n", attribute, c.lo, c.hi, path.string());
}

// --colour-range: two finite numbers lo < hi, and only with --colour-by (docs/reliability.md F2: it
// used to be checked after the mesh was written, and 1,0 was taken for [1, 2]).
void check_colour_range(const std::vector<float>& range, const std::string& colour_by) {
  if (range.empty()) return;
  require(!colour_by.empty(), "--colour-range needs --colour-by", "--colour-range",
          "add --colour-by sigma, inlier_probability (psdf) or weight (tsdf), or leave --colour-range out");
  require(range.size() == 2, fmt::format("give the colour range as lo,hi ({} numbers given)", range.size()),
          "--colour-range", "e.g. --colour-range 0,0.5");
  require(std::isfinite(range[0]) && std::isfinite(range[1]) && range[0] < range[1],
          fmt::format("the colour range must be two finite numbers lo < hi, got {},{}", range[0], range[1]),
          "--colour-range", "e.g. --colour-range 0,0.5");
}

void run_fuse(const CLI::App& sub, FuseArgs& args) {
  std::set<std::string> from_config;
  if (!args.config_file.empty()) from_config = apply_config_file(args.config_file, sub, args.config);
  const FuseConfig& config = args.config;
  config.validate();
  require(!args.out.empty(), "no output file given", "--out", "give --out mesh.ply");
  const std::filesystem::path out(args.out);
  require(out.extension() == ".ply", "the output must be a .ply file", "--out " + args.out, "name it mesh.ply");
  require(!out.has_parent_path() || !std::filesystem::exists(out.parent_path()) ||
              std::filesystem::is_directory(out.parent_path()),
          "the output's folder is a file", "--out " + args.out, "give a path such as out/mesh.ply");

  if (!args.colour_by.empty()) {
    const std::vector<std::string> attributes = fusion::vertex_attribute_names(config.method);
    require(std::find(attributes.begin(), attributes.end(), args.colour_by) != attributes.end(),
            "method " + fusion::to_string(config.method) + " gives no vertex attribute '" + args.colour_by + "'", "--colour-by",
            "use " + fmt::format("{}", fmt::join(attributes, " or ")));
  }
  check_colour_range(args.colour_range, args.colour_by);
  // PSDF-only inputs given to a TSDF method are not read: say so (docs/reliability.md, F11).
  if (!config.is_psdf()) {
    const std::string method = fusion::to_string(config.method);
    if (!config.inlier_model.empty())
      spdlog::warn("--inlier-model {} is ignored: method {} uses no inlier model (the psdf methods do)",
                   config.inlier_model, method);
    if (!args.observation_cache.empty())
      spdlog::warn("--observation-cache {} is ignored: method {} keeps no observation maps (the psdf methods do)",
                   args.observation_cache, method);
  }
  const auto sequence = io::open_depth_sequence(args.input, args.robi, args.data_root);
  const std::vector<size_t> views = io::select_views(config.views, sequence->size(), "--views " + config.views);

  ThreadLimit threads(config.threads);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<size_t> snapshots = io::parse_counts(args.snapshots, true, "--snapshots", "write counts such as 10,30,88");
  // A count past the selected views would give no snapshot, silently (docs/reliability.md, F11).
  // A count equal to it is the final mesh, --out itself, and stays accepted.
  for (const size_t count : snapshots)
    require(count <= views.size(),
            fmt::format("a snapshot after {} views, but only {} views are selected", count, views.size()),
            "--snapshots " + args.snapshots,
            fmt::format("give view counts of at most {} (the mesh after all {} views is --out), or select more --views",
                        views.size(), views.size()));
  std::optional<io::RobiScene> scene;
  if (config.is_psdf()) {
    require(io::looks_like_robi_scene(args.input), "the PSDF needs a ROBI scene with stereo pattern pairs", args.input,
            "give a ROBI scene folder (.../<Object>/Scene_<n>) or use --method tsdf for depth-only input");
    scene = io::read_robi_scene(args.input, args.robi);
  }
  fusion::SceneFusionInputs inputs;
  inputs.sequence = sequence.get();
  inputs.robi = scene ? &*scene : nullptr;
  inputs.observation_cache = args.observation_cache;
  inputs.load_volume = args.load_volume;
  const auto fusion = fusion::make_scene_fusion(config, inputs);
  if (!args.load_volume.empty()) {
    const ResumeCheck check{sub, from_config, args.config_file, args.load_volume};
    const fusion::MethodConfig& resumed = fusion->config();
    check("--voxel-mm", config.grid.voxel_size_mm, resumed.grid.voxel_size_mm);
    check("--block-size", config.grid.block_size, resumed.grid.block_size);
    check("--truncation-mm", config.integration.truncation_mm, resumed.integration.truncation_mm);
    // The update settings the volume records (fusion/volume_parameters.h; none in a version-1 file).
    check("--sdf-distance", fusion::to_string(config.integration.distance), fusion::to_string(resumed.integration.distance));
    check("--max-incidence-deg", config.integration.max_incidence_deg, resumed.integration.max_incidence_deg);
    check("--max-weight", config.tsdf.max_weight, resumed.tsdf.max_weight);
    check("--kappa", config.psdf.kappa, resumed.psdf.kappa);
    check("--constant-tau-mm", config.psdf.constant_tau_mm, resumed.psdf.constant_tau_mm);
    check("--min-tau-mm", config.psdf.min_tau_mm, resumed.psdf.min_tau_mm);
  }
  // The output folder is created (like every output path) once the input is known to be good.
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  Progress progress("fusing", views.size());
  std::vector<std::filesystem::path> written_snapshots;
  fusion::FuseViewsOptions loop;
  loop.snapshots = snapshots;
  loop.progress = [&](size_t, size_t, const std::string& name) { progress.step(name); };
  loop.snapshot = [&](size_t count, const Mesh& mesh) {
    written_snapshots.push_back(snapshot_path(out, count));
    io::write_ply(written_snapshots.back(), mesh);
  };
  const fusion::FuseViewsSummary summary = fusion::fuse_views(*fusion, views, loop);
  progress.done();
  const Mesh mesh = fusion->extract_mesh();
  if (!args.save_volume.empty()) fusion->save_volume(args.save_volume);
  io::write_ply(out, mesh);
  if (!args.colour_by.empty()) write_coloured(out, mesh, args.colour_by, args.colour_range, config);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary.empty_views > 0)
    std::cerr << "warning: " << summary.empty_views << " of " << views.size() << " views had no valid depth\n";
  if (mesh.num_vertices() == 0)
    std::cerr << "warning: the mesh is empty: no voxel passed the " << fusion::to_string(config.method)
              << " surface gate"
              << (config.method == fusion::FusionMethod::TsdfWthr ? fmt::format(" (W_thr {} with {} views)", config.tsdf.weight_threshold,
                                                             views.size())
                                               : std::string())
              << "; check --views, --depth-min-mm / --depth-max-mm and the gate (--weight-threshold, "
                 "--sigma-threshold-mm, --inlier-threshold)\n";
  std::cout << fmt::format("{}: {} views, {} blocks, {} voxels, {} vertices, {} triangles, {:.2f} s -> {}\n",
                           fusion::to_string(config.method), views.size(), fusion->num_blocks(), fusion->num_voxels(),
                           mesh.num_vertices(), mesh.num_triangles(), seconds, out.string());
  for (const auto& path : written_snapshots) std::cout << "snapshot -> " << path.string() << "\n";
}

const RegisterCommand reg("fuse", [](CLI::App& app) {
  auto args = std::make_shared<FuseArgs>();
  CLI::App* sub = app.add_subcommand("fuse", "fuse depth maps (ROBI scene folder or manifest.json) into a mesh");
  sub->add_option("input", args->input, "ROBI scene folder (.../<Object>/Scene_<n>) or frame manifest .json")->required();
  sub->add_option("--out", args->out, "output mesh (.ply, binary)")->required();
  sub->add_option("--config", args->config_file, "JSON file with the same keys as the flags (flags win)");
  sub->add_option("--camera-dir", args->robi.camera_dir, "folder with Ensenso_{LEFT,RIGHT,DEPTH}.yml when <root>/cam has none");
  sub->add_option("--data-root", args->data_root, "root folder for a manifest's relative paths");
  sub->add_option("--snapshots", args->snapshots, "also mesh after these view counts, e.g. 10,30,88 (mesh_views10.ply ...)");
  sub->add_option("--save-volume", args->save_volume, "also save the fused volume (versioned, checksummed)");
  sub->add_option("--load-volume", args->load_volume, "start from a saved volume and fuse the views into it");
  sub->add_option("--observation-cache", args->observation_cache,
                  "PSDF: keep each view's confidence / pi / sigma maps in this folder and reuse them");
  sub->add_option("--colour-by", args->colour_by,
                  "also write <out>_<attr>.ply with vertex colours from sigma, inlier_probability or weight");
  sub->add_option("--colour-range", args->colour_range, "lo,hi of the colour map (default sigma 0..sigma_thr, pi 0..1)")
      ->delimiter(',');
  add_fuse_flags(*sub, args->config);
  sub->callback([sub, args] { run_fuse(*sub, *args); });
}, {kDepthRangeFieldFlags, kTruncationBandFieldFlags});

}  // namespace
}  // namespace binfuse::cli
