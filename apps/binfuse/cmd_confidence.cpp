// binfuse confidence: photometric confidence C (SPEC §3) of one stereo pair with its depth or
// disparity map, or of every view of a ROBI scene; optionally the inlier probability (SPEC §4),
// an evaluation against ground truth (sparsification AUC) and a Fig. 3a-style picture.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/image_files.h"
#include "binfuse/io/number_list.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_model.h"
#include "binfuse/stereo/pair_confidence.h"
#include "binfuse/stereo/scene_confidence.h"
#include "command.h"
#include "confidence_flags.h"

namespace binfuse::cli {
namespace {

struct ConfidenceArgs {
  std::string scene;
  std::string left, right, depth, disparity, camera, right_camera;
  io::RobiReadOptions robi;
  double disparity_scale = 1.0;
  int shift_sign = 1;
  int min_shift = 0, max_shift = 0;
  bool match_sgbm = false;
  std::string out, cost_curve, model, out_probability, gt_depth, gt_disparity, report, figure;
  std::string truth = "auto";
  int threads = 0;
  stereo::ConfidenceConfig config;
  CLI::Option* min_opt = nullptr;
  CLI::Option* max_opt = nullptr;
};

stereo::InlierModel load_model(const std::string& spec) {
  return spec == "builtin" ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(spec);
}

// The pixel x,y of --cost-curve (column, row).
cv::Point cost_curve_pixel(const std::string& spec) {
  const std::string fix = "give the pixel as x,y (column, row), e.g. --cost-curve 200,150";
  const std::vector<double> xy = io::parse_numbers(spec, 2, "--cost-curve", fix);
  for (const double v : xy)
    require(v == std::floor(v) && std::abs(v) < 1e9, "the pixel '" + spec + "' is not whole numbers",
            "--cost-curve " + spec, fix);
  return {static_cast<int>(xy[0]), static_cast<int>(xy[1])};
}

void print_cost_curve(const stereo::PixelCostCurve& c, const cv::Point& pixel) {
  std::cout << "shift,cost,local_minimum,assigned\n";
  for (const auto& p : c.curve) {
    const bool is_min = c.confidence && std::ranges::count(c.confidence->local_minima, p.shift) > 0;
    std::cout << fmt::format("{},{:.6f},{},{}\n", p.shift, p.cost, is_min ? 1 : 0, p.shift == c.s1 ? 1 : 0);
  }
  if (c.confidence) {
    std::cerr << fmt::format("pixel ({}, {}): assigned shift {:.2f} -> {}, {} local minima, C_MLM {:.4f}, C {:.4f}\n",
                             pixel.x, pixel.y, c.assigned_shift, c.s1, c.confidence->local_minima.size(),
                             c.confidence->mlm, c.confidence->confidence);
  } else {
    std::cerr << fmt::format("pixel ({}, {}): no assigned shift in the range\n", pixel.x, pixel.y);
  }
}

// Validate everything, then compute everything, then write (docs/reliability.md F1): every option
// combination and output path is checked before any input is read, every input (the model and the
// ground truth included) is read and every result (probability map, evaluation, figure) computed
// before the first output is written, so an error never leaves an existing --out replaced.
void run_pair(ConfidenceArgs& a) {
  require(!a.left.empty() && !a.right.empty(), "a pair needs --left and --right", "binfuse confidence",
          "give --left L.bmp --right R.bmp, or a ROBI scene folder");
  const int sources = int(!a.depth.empty()) + int(!a.disparity.empty()) + int(a.match_sgbm);
  require(sources == 1, "give exactly one of --depth, --disparity, --match-sgbm", "binfuse confidence",
          "--depth D.png (with --camera) for a ROBI-like rig, --disparity D.png for a plain rectified pair");
  require((a.min_opt->count() > 0) == (a.max_opt->count() > 0), "give both --min-shift and --max-shift or neither",
          "--min-shift/--max-shift", "e.g. --min-shift 0 --max-shift 63");
  // Said here in terms of the flags (F10): the library would blame the map for an empty range.
  require(a.min_opt->count() == 0 || a.min_shift <= a.max_shift,
          fmt::format("the shift range [{}, {}] is empty", a.min_shift, a.max_shift), "--min-shift/--max-shift",
          "give --min-shift <= --max-shift, e.g. --min-shift 0 --max-shift 63");
  require(!a.out.empty(), "no output file given", "--out", "give --out conf.tiff");
  require(a.model.empty() || !a.out_probability.empty(), "--model needs --out-probability", "--out-probability",
          "give --out-probability pi.tiff");
  require(a.out_probability.empty() || !a.model.empty(), "--out-probability needs --model", "--model",
          "give --model builtin (the shipped model) or --model inlier_model.json");
  require(a.report.empty() || !a.gt_depth.empty() || !a.gt_disparity.empty(), "--report needs ground truth",
          "--report", "give --gt-disparity or --gt-depth");
  require(!a.match_sgbm || a.min_opt->count() > 0, "--match-sgbm needs the search range", "--min-shift/--max-shift",
          "e.g. --min-shift 0 --max-shift 63 for Middlebury 2003");
  require((a.depth.empty() && a.gt_depth.empty()) || !a.camera.empty(),
          "a depth map needs the camera (focal length, baseline, principal points)", "--camera",
          "give --camera <folder with Ensenso_*.yml> or --camera left.yml");
  io::check_output_file(a.out, "--out", {".tif", ".tiff"});
  if (!a.out_probability.empty()) io::check_output_file(a.out_probability, "--out-probability", {".tif", ".tiff"});
  if (!a.report.empty()) io::check_output_file(a.report, "--report");
  if (!a.figure.empty()) io::check_output_file(a.figure, "--figure", {".png"});

  // Read every input and compute every result (stereo::pair_confidence).
  stereo::PairConfidenceRequest request;
  request.left = a.left;
  request.right = a.right;
  request.files = {a.depth, a.disparity, a.gt_depth, a.gt_disparity, {}, a.disparity_scale, a.shift_sign, {}};
  if (a.min_opt->count() > 0) request.files.range = stereo::ShiftRange{a.min_shift, a.max_shift};
  request.camera = a.camera;
  request.right_camera = a.right_camera;
  if (!a.cost_curve.empty()) request.cost_curve_pixel = cost_curve_pixel(a.cost_curve);
  request.model = a.model;
  request.evaluate = !a.report.empty();
  request.figure = !a.figure.empty();
  request.config = a.config;
  ThreadLimit threads(a.threads);
  const stereo::PairConfidence r = [&] {
    try {
      return stereo::pair_confidence(request);
    } catch (const Error& e) {
      // The NCC check names the range "shift range" (too wide); given by the flags, it is theirs (F10).
      if (e.where() != "shift range" || a.min_opt->count() == 0) throw;
      throw Error(e.problem(), "--min-shift/--max-shift", "narrow --min-shift/--max-shift to the shifts of the pair");
    }
  }();
  const stereo::ConfidenceMaps& maps = r.maps;
  const stereo::PairShifts& shifts = r.shifts;
  if (r.cost_curve) print_cost_curve(*r.cost_curve, *request.cost_curve_pixel);
  if (maps.pixels_outside_range > 0)
    spdlog::warn("{} of {} pixels have their assigned shift outside [{}, {}]: confidence NaN",
                 maps.pixels_outside_range, maps.pixels_with_shift, shifts.range.min_shift, shifts.range.max_shift);

  // Write.
  io::write_float_tiff(a.out, maps.confidence);
  std::cout << fmt::format("confidence of {} pixels over shifts [{}, {}] -> {}\n", maps.pixels_with_shift,
                           shifts.range.min_shift, shifts.range.max_shift, a.out);
  if (!a.model.empty()) io::write_float_tiff(a.out_probability, r.probability);
  if (r.evaluation) {
    io::write_bytes_atomically(a.report, r.evaluation->to_json());
    std::cout << stereo::summary(*r.evaluation) << " -> " << a.report << "\n";
  }
  if (!a.figure.empty()) io::write_png(a.figure, r.figure);
}

void run_scene(ConfidenceArgs& a) {
  require(!a.out.empty(), "no output folder given", "--out", "give --out <folder> for CONF_<view>.tiff");
  stereo::SceneConfidenceConfig config{a.config, stereo::truth_depth_from_string(a.truth, "--truth"), {}};
  io::check_output_folder(a.out, "--out");  // before the scene is read (F7)
  const io::RobiScene scene = io::read_robi_scene(a.scene, a.robi);
  std::optional<stereo::InlierModel> model;
  if (!a.model.empty()) model = load_model(a.model);
  ThreadLimit threads(a.threads);
  const std::filesystem::path out(a.out);
  io::create_output_folder(out, "--out");
  const auto result = stereo::scene_confidence(scene, config, [&](const auto& view, const auto& maps) {
    io::write_float_tiff(out / ("CONF_" + view.name + ".tiff"), maps.confidence);
    if (model) io::write_float_tiff(out / ("PI_" + view.name + ".tiff"), model->probability_map(maps.confidence));
    if (view.evaluation) std::cout << view.name << ": " << stereo::summary(*view.evaluation) << "\n";
  });
  if (result.pooled) std::cout << "all views: " << stereo::summary(*result.pooled) << "\n";
  for (const auto& m : result.materials) std::cout << m.material << ": " << stereo::summary(m.evaluation) << "\n";
  io::write_bytes_atomically(out / "confidence_report.json", stereo::to_json(result, config));
  std::cout << fmt::format("{} of {} views -> {}\n", result.views.size(), scene.views.size(), out.string());
}

const RegisterCommand reg("confidence", [](CLI::App& app) {
  auto a = std::make_shared<ConfidenceArgs>();
  CLI::App* sub = app.add_subcommand(
      "confidence", "photometric confidence (NCC + MLM, SPEC §3) of a stereo pair's depth/disparity, or of a ROBI scene");
  sub->add_option("scene", a->scene, "ROBI scene folder (.../<Object>/Scene_<n>): all views, --out is a folder");
  sub->add_option("--left", a->left, "left rectified (pattern) image; colour is converted to grey");
  sub->add_option("--right", a->right, "right rectified (pattern) image");
  sub->add_option("--depth", a->depth, "raw depth: 16-bit PNG (x depth_unit) or float TIFF, mm; needs --camera");
  sub->add_option("--disparity", a->disparity, "raw disparity of a plain rectified pair (PNG/TIFF)");
  sub->add_flag("--match-sgbm", a->match_sgbm, "compute the raw disparity with OpenCV StereoSGBM over --min/--max-shift");
  sub->add_option("--disparity-scale", a->disparity_scale, "shift = sign x scale x stored value (Middlebury: 0.25)")
      ->capture_default_str();
  sub->add_option("--shift-sign", a->shift_sign, "+1: x_r = x_l - d (Middlebury), -1: x_r = x_l + d")
      ->capture_default_str();
  sub->add_option("--camera", a->camera, "camera folder (Ensenso_{LEFT,RIGHT,DEPTH}.yml) or the left camera's YAML");
  sub->add_option("--right-camera", a->right_camera, "right camera YAML when --camera is a file (default: the left)");
  sub->add_option("--camera-dir", a->robi.camera_dir, "scene mode: camera folder when <root>/cam has none");
  a->min_opt = sub->add_option("--min-shift", a->min_shift, "smallest shift x_l - x_r searched (default: from the map)");
  a->max_opt = sub->add_option("--max-shift", a->max_shift, "largest shift searched");
  sub->add_option("--out", a->out, "confidence TIFF (pair) or output folder (scene)")->required();
  sub->add_option("--cost-curve", a->cost_curve, "x,y: print that pixel's cost curve as CSV to stdout");
  sub->add_option("--model", a->model, "inlier model JSON, or 'builtin' (the shipped model): also write the inlier probability");
  sub->add_option("--out-probability", a->out_probability, "inlier probability TIFF (pair mode, with --model)");
  sub->add_option("--gt-disparity", a->gt_disparity, "ground-truth disparity (same scale and sign flags)");
  sub->add_option("--gt-depth", a->gt_depth, "ground-truth depth (as --depth)");
  sub->add_option("--report", a->report, "evaluation JSON: sparsification curves and AUC vs NCC alone and left-right");
  sub->add_option("--figure", a->figure, "PNG: confidence over disparity | error map (as the paper's Fig. 3a)");
  sub->add_option("--truth", a->truth, "scene mode: auto, exact (Sim/Exact_Depth) or sprayed (GT_Depth_Raw)")
      ->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  add_confidence_flags(*sub, a->config);
  sub->callback([a] {
    stereo::validate(a->config);
    if (!a->scene.empty()) {
      require(a->left.empty() && a->right.empty(), "give a scene folder or --left/--right, not both",
              "binfuse confidence", "drop one of them");
      run_scene(*a);
    } else {
      run_pair(*a);
    }
  });
}, confidence_field_flags({{"cost curve pixel", "--cost-curve"}}));

}  // namespace
}  // namespace binfuse::cli
