// Validation of the geometric uncertainty (issue 5 item 5, the paper's Fig. 5): the same view is
// depth-measured 50 times with independent sensor noise; the per-pixel standard deviation of the
// raw depth ("measured") is compared with sigma_p estimated from a single depth map, per
// material (Pearson and Spearman correlation, scatter plot), and sigma is scored as an outlier
// detector (|raw - exact| > 1 mm) by its ROC AUC. Both forms of SPEC §5 are run, and the centered
// form once more expressed along depth (SigmaDirection::depth), the direction the measured std has.
//
//   validate_geometry sim      [--scale 0.5] [--renders 50] --out DIR   (needs the simulator)
//   validate_geometry analytic [--scale 0.5] [--renders 50] --out DIR   (plane + sphere + box)
//
// Writes DIR/<mode>_scatter_<form>.png, DIR/<mode>_fig5a_<form>.png (estimated | measured, same
// colour scale) and DIR/<mode>_results.md (the tables for docs/geometric-uncertainty.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "geometry/analytic_scene.h"

#ifdef BINFUSE_HAVE_SIM
#include "binfuse/sim/matcher.h"
#include "binfuse/sim/parts.h"
#include "binfuse/sim/ray_scene.h"
#include "binfuse/sim/renderer.h"
#endif

namespace {

using namespace binfuse;

// One view measured many times: raw depth per render, exact depth, a material name per pixel.
struct Stack {
  Camera camera;
  std::vector<DepthImage> raw;
  DepthImage exact;
  cv::Mat_<int32_t> material;             // index into material_names, -1 = none
  std::vector<std::string> material_names;
  std::string description;
};

#ifdef BINFUSE_HAVE_SIM
Stack simulated_stack(double scale, int renders) {
  sim::SimScene scene;
  const std::vector<std::string> names = sim::part_names();
  // One of each of the seven parts, resting upright on the bin floor on a grid ("low" bin).
  for (const auto& n : names) scene.parts.push_back(sim::make_part(n));
  for (size_t i = 0; i < scene.parts.size(); ++i) {
    const auto& mesh = scene.parts[i].mesh;
    float min_z = std::numeric_limits<float>::infinity();
    for (const auto& v : mesh.vertices) min_z = std::min(min_z, v.z());
    const double x = -90.0 + 60.0 * static_cast<double>(i % 4);
    const double y = i < 4 ? -40.0 : 40.0;
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(x, y, -static_cast<double>(min_z));
    scene.objects.push_back({static_cast<int>(i), T});
  }
  const sim::RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(scale);
  // The top-centre view, slightly off-axis as ROBI's top view.
  const Pose pose = look_at({10.0, -60.0, 450.0}, {0.0, 0.0, 0.0}, Eigen::Vector3d::UnitY());
  sim::RenderConfig config;
  config.projector_off_images = false;
  config.sprayed_images = false;
  const sim::ShiftRange range = sim::shift_range_for_bin(rig, pose, scene.bin);
  Stack s;
  s.camera = rig.left;
  for (int r = 0; r < renders; ++r) {
    const sim::ViewImages v = sim::render_view(rays, rig, pose, config, static_cast<uint64_t>(1000 + r));
    s.raw.push_back(sim::match_depth(v.pattern_left, v.pattern_right, rig, range, sim::MatcherConfig{}));
    if (r == 0) {
      s.exact = v.exact_depth.clone();
      s.material = cv::Mat_<int32_t>(v.material_ids.size(), -1);
      // Group by material name (several parts share one material).
      std::vector<int32_t> group;
      for (const auto& m : rays.materials()) {
        const auto it = std::find(s.material_names.begin(), s.material_names.end(), m.name);
        group.push_back(static_cast<int32_t>(it - s.material_names.begin()));
        if (it == s.material_names.end()) s.material_names.push_back(m.name);
      }
      for (int y = 0; y < v.material_ids.rows; ++y)
        for (int x = 0; x < v.material_ids.cols; ++x)
          if (v.material_ids(y, x) > 0) s.material(y, x) = group[static_cast<size_t>(v.material_ids(y, x) - 1)];
    }
    std::cerr << "\rrender " << r + 1 << "/" << renders << std::flush;
  }
  std::cerr << "\n";
  s.description = fmt::format(
      "simulator (src/binfuse/sim): the seven procedural parts upright on the bin floor, top view from "
      "450 mm, image scale {}, {} renders with independent sensor noise (seeds 1000..{}), SGBM matcher",
      scale, renders, 999 + renders);
  return s;
}
#endif

Stack analytic_stack(double scale, int renders, double outlier_fraction) {
  Stack s;
  s.camera = test::ensenso_left_camera(scale);
  const test::RenderedScene scene = test::render_analytic_scene(s.camera);
  test::NoiseModel noise;
  noise.outlier_fraction = outlier_fraction;
  for (int r = 0; r < renders; ++r) s.raw.push_back(test::add_depth_noise(scene, noise, static_cast<uint32_t>(1000 + r)));
  s.exact = scene.depth;
  s.material = cv::Mat_<int32_t>(scene.label.size(), -1);
  for (int y = 0; y < scene.label.rows; ++y)
    for (int x = 0; x < scene.label.cols; ++x)
      if (scene.label(y, x) > 0) s.material(y, x) = scene.label(y, x) - 1;
  s.material_names = {fmt::format("plane ({} px)", noise.sigma_disparity_px[1]),
                      fmt::format("sphere ({} px)", noise.sigma_disparity_px[2]),
                      fmt::format("box ({} px)", noise.sigma_disparity_px[3])};
  s.description = fmt::format(
      "analytic scene (tests/geometry/analytic_scene.h): plane + sphere + box, depth noise "
      "sigma_z = z^2/(f B) sigma_d with sigma_d per object, image scale {}, {} noise draws, "
      "outliers {:.0f}% (2-10 mm)",
      scale, renders, 100 * outlier_fraction);
  return s;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  if (a.size() < 3) return std::nan("");
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return v[i] < v[j]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;  // ties get their mean rank
    for (size_t m = i; m <= j; ++m) r[order[m]] = mid;
    i = j + 1;
  }
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) { return pearson(ranks(a), ranks(b)); }

// ROC AUC of score as a detector of positives (Mann-Whitney U with mid-ranks).
double auc(const std::vector<double>& score, const std::vector<uint8_t>& positive) {
  const std::vector<double> r = ranks(score);
  double rank_sum = 0, pos = 0;
  for (size_t i = 0; i < r.size(); ++i)
    if (positive[i]) {
      rank_sum += r[i];
      ++pos;
    }
  const double neg = static_cast<double>(r.size()) - pos;
  if (pos == 0 || neg == 0) return std::nan("");
  return (rank_sum - pos * (pos + 1) / 2) / (pos * neg);
}

cv::Scalar colour_of(int i) {
  static const cv::Scalar table[] = {{230, 120, 40}, {40, 40, 220}, {40, 170, 40}, {200, 40, 200},
                                     {0, 160, 230},  {130, 130, 0}, {90, 90, 90},  {0, 90, 180},
                                     {180, 0, 90},   {60, 200, 200}};
  return table[static_cast<size_t>(i) % 10];
}

// Log-log scatter of estimated vs measured, 0.01 .. 10 mm, one colour per material.
cv::Mat scatter(const std::vector<double>& est, const std::vector<double>& meas, const std::vector<int>& mat,
                const std::vector<std::string>& names, const std::string& title) {
  const int W = 640, H = 640, m0 = 70, m1 = 20;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double lo = std::log10(0.01), hi = std::log10(10.0);
  auto px = [&](double v) { return m0 + static_cast<int>((std::log10(std::clamp(v, 0.01, 10.0)) - lo) / (hi - lo) * (W - m0 - m1)); };
  auto py = [&](double v) { return H - m0 - static_cast<int>((std::log10(std::clamp(v, 0.01, 10.0)) - lo) / (hi - lo) * (H - m0 - m1)); };
  for (double t : {0.01, 0.1, 1.0, 10.0}) {
    cv::line(img, {px(t), m1}, {px(t), H - m0}, cv::Scalar(225, 225, 225));
    cv::line(img, {m0, py(t)}, {W - m1, py(t)}, cv::Scalar(225, 225, 225));
    cv::putText(img, fmt::format("{:g}", t), {px(t) - 12, H - m0 + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
    cv::putText(img, fmt::format("{:g}", t), {8, py(t) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  }
  cv::line(img, {px(0.01), py(0.01)}, {px(10), py(10)}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::mt19937 rng(1);
  std::vector<size_t> idx(est.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  if (idx.size() > 20000) idx.resize(20000);
  for (size_t i : idx) cv::circle(img, {px(meas[i]), py(est[i])}, 1, colour_of(mat[i]), cv::FILLED);
  cv::putText(img, "measured std of raw depth over the renders (mm)", {m0 + 40, H - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  cv::putText(img, "estimated sigma (mm)", {m0 + 5, m1 + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  cv::putText(img, title, {m0 + 5, m1 + 35}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  std::map<int, bool> used;
  for (int m : mat) used[m] = true;
  int row = 0;
  for (const auto& [m, _] : used) {
    cv::circle(img, {W - 230, m1 + 60 + 18 * row}, 4, colour_of(m), cv::FILLED);
    cv::putText(img, names[static_cast<size_t>(m)], {W - 220, m1 + 65 + 18 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0));
    ++row;
  }
  return img;
}

cv::Mat colour_map(const cv::Mat_<float>& v, double max_mm) {
  cv::Mat_<uint8_t> scaled(v.size());
  for (int y = 0; y < v.rows; ++y)
    for (int x = 0; x < v.cols; ++x) scaled(y, x) = cv::saturate_cast<uint8_t>(v(y, x) / max_mm * 255.0);
  cv::Mat c;
  cv::applyColorMap(scaled, c, cv::COLORMAP_TURBO);
  c.setTo(cv::Scalar(0, 0, 0), v <= 0.0f);
  return c;
}

int run(int argc, char** argv) {
  std::string mode = argc > 1 ? argv[1] : "";
  double scale = 0.5;
  int renders = 50;
  std::string out;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--scale") scale = std::stod(v);
    else if (k == "--renders") renders = std::stoi(v);
    else if (k == "--out") out = v;
  }
  require(mode == "sim" || mode == "analytic", "unknown mode '" + mode + "'", "validate_geometry",
          "use: validate_geometry sim|analytic [--scale 0.5] [--renders 50] --out DIR");
  require(!out.empty(), "no output folder", "--out", "give --out DIR");
  require(renders >= 3, "need at least 3 renders", "--renders", "use e.g. 50");
  std::filesystem::create_directories(out);
  Stack s;
  Stack outliers;  // views scored for the AUC (the same stack for the simulator)
  if (mode == "sim") {
#ifdef BINFUSE_HAVE_SIM
    s = simulated_stack(scale, renders);
#else
    throw Error("this build has no simulator", "validate_geometry sim", "build with src/binfuse/sim");
#endif
  } else {
    s = analytic_stack(scale, renders, 0.0);
  }
  const int W = s.exact.cols, H = s.exact.rows;
  // Measured: per-pixel std over the renders where the pixel has raw depth in >= 80% of them.
  cv::Mat_<float> measured(H, W, 0.0f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double sum = 0, sq = 0;
      int n = 0;
      for (const auto& d : s.raw)
        if (is_valid_depth(d(y, x))) {
          sum += d(y, x);
          sq += static_cast<double>(d(y, x)) * d(y, x);
          ++n;
        }
      if (n < static_cast<int>(0.8 * static_cast<double>(renders)) || n < 3) continue;
      const double mean = sum / n;
      measured(y, x) = static_cast<float>(std::sqrt(std::max(0.0, (sq - n * mean * mean) / (n - 1))));
    }
  std::vector<DepthImage> scored;  // depth maps scored as outlier detector
  if (mode == "analytic") {
    const Stack o = analytic_stack(scale, 10, 0.02);
    scored = o.raw;
  } else {
    scored.assign(s.raw.begin(), s.raw.begin() + std::min<ptrdiff_t>(10, static_cast<ptrdiff_t>(s.raw.size())));
  }
  std::ofstream md(std::filesystem::path(out) / (mode + "_results.md"));
  md << "Setting: " << s.description << ".\n\n";
  md << "Estimated: sigma of the first depth map alone (as the paper's Fig. 5) and, in the last two "
        "columns, sigma averaged over all renders (which removes the estimate's own sampling noise).\n\n";
  md << "| form | material | pixels | Pearson | Spearman | median estimated / measured | Pearson (mean sigma) | "
        "Spearman (mean sigma) |\n|---|---|---|---|---|---|---|---|\n";
  std::string auc_table = "| form | scored pixels | outliers (> 1 mm) | AUC of sigma | AUC of |eps_p| |\n|---|---|---|---|---|\n";
  struct Variant {
    geometry::SigmaForm form;
    geometry::SigmaDirection direction;
  };
  for (const Variant variant : {Variant{geometry::SigmaForm::centered, geometry::SigmaDirection::normal},
                                Variant{geometry::SigmaForm::paper, geometry::SigmaDirection::normal},
                                Variant{geometry::SigmaForm::centered, geometry::SigmaDirection::depth}}) {
    geometry::GeometricUncertaintyConfig cfg;
    cfg.form = variant.form;
    cfg.direction = variant.direction;
    const auto est = geometry::geometric_uncertainty(s.raw[0], s.camera, cfg);
    cv::Mat_<float> mean_sigma(H, W, 0.0f);
    cv::Mat_<int32_t> mean_count(H, W, 0);
    for (const auto& d : s.raw) {
      const auto r = geometry::geometric_uncertainty(d, s.camera, cfg);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          if (r.sigma_mm(y, x) > 0) {
            mean_sigma(y, x) += r.sigma_mm(y, x);
            ++mean_count(y, x);
          }
    }
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (mean_count(y, x) > 0) mean_sigma(y, x) /= static_cast<float>(mean_count(y, x));
    std::map<int, std::vector<double>> e_by, m_by, a_by;
    std::vector<double> e_all, m_all, a_all;
    std::vector<int> mat_all;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float e = est.sigma_mm(y, x), m = measured(y, x), a = mean_sigma(y, x);
        const int mat = s.material(y, x);
        if (e <= 0 || m <= 0 || a <= 0 || mat < 0) continue;
        e_by[mat].push_back(e);
        m_by[mat].push_back(m);
        a_by[mat].push_back(a);
        e_all.push_back(e);
        m_all.push_back(m);
        a_all.push_back(a);
        mat_all.push_back(mat);
      }
    auto ratio = [](std::vector<double> e, std::vector<double> m) {
      std::vector<double> r;
      for (size_t i = 0; i < e.size(); ++i) r.push_back(e[i] / m[i]);
      std::nth_element(r.begin(), r.begin() + static_cast<ptrdiff_t>(r.size() / 2), r.end());
      return r.empty() ? std::nan("") : r[r.size() / 2];
    };
    const std::string fname = geometry::to_string(variant.form) +
                              (variant.direction == geometry::SigmaDirection::depth ? "-depth" : "");
    md << fmt::format("| {} | all | {} | {:.3f} | {:.3f} | {:.2f} | {:.3f} | {:.3f} |\n", fname, e_all.size(),
                      pearson(e_all, m_all), spearman(e_all, m_all), ratio(e_all, m_all), pearson(a_all, m_all),
                      spearman(a_all, m_all));
    for (const auto& [mat, ev] : e_by) {
      if (ev.size() < 50) continue;
      md << fmt::format("| {} | {} | {} | {:.3f} | {:.3f} | {:.2f} | {:.3f} | {:.3f} |\n", fname,
                        s.material_names[static_cast<size_t>(mat)], ev.size(), pearson(ev, m_by[mat]),
                        spearman(ev, m_by[mat]), ratio(ev, m_by[mat]), pearson(a_by[mat], m_by[mat]),
                        spearman(a_by[mat], m_by[mat]));
    }
    cv::imwrite((std::filesystem::path(out) / (mode + "_scatter_" + fname + ".png")).string(),
                scatter(e_all, m_all, mat_all, s.material_names,
                        fmt::format("{} form: Pearson {:.2f}, Spearman {:.2f}", fname, pearson(e_all, m_all),
                                    spearman(e_all, m_all))));
    cv::Mat left = colour_map(est.sigma_mm, 1.0), right = colour_map(measured, 1.0), both;
    cv::hconcat(left, right, both);
    cv::imwrite((std::filesystem::path(out) / (mode + "_fig5a_" + fname + ".png")).string(), both);
    // Outlier detection: |raw - exact| > 1 mm, sigma (and |eps_p|) as the score.
    std::vector<double> score, eps_score;
    std::vector<uint8_t> positive;
    for (const auto& d : scored) {
      const auto r = geometry::geometric_uncertainty(d, s.camera, cfg);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          if (r.sigma_mm(y, x) <= 0 || !(s.exact(y, x) > 0)) continue;
          score.push_back(r.sigma_mm(y, x));
          eps_score.push_back(std::abs(r.offset_mm(y, x)));
          positive.push_back(std::abs(d(y, x) - s.exact(y, x)) > 1.0f ? 1 : 0);
        }
    }
    const size_t npos = static_cast<size_t>(std::count(positive.begin(), positive.end(), uint8_t{1}));
    auc_table += fmt::format("| {} | {} | {} ({:.2f}%) | {:.3f} | {:.3f} |\n", fname, score.size(), npos,
                             100.0 * static_cast<double>(npos) / static_cast<double>(std::max<size_t>(1, score.size())),
                             auc(score, positive), auc(eps_score, positive));
    md << "";
    std::cerr << fname << " done\n";
  }
  md << "\nOutlier detection on " << scored.size() << " depth maps (" << (mode == "analytic" ? "with 2% outliers" : "the first renders")
     << "):\n\n" << auc_table;
  md.close();
  std::cout << std::ifstream(std::filesystem::path(out) / (mode + "_results.md")).rdbuf();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
