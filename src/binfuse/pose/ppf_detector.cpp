#include "binfuse/pose/ppf_detector.h"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <memory>
#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/geometry/normals.h"
#include "binfuse/pose/pose_clustering.h"
#include "binfuse/pose/sampling.h"

namespace binfuse::pose {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void PpfConfig::validate(const std::string& where) const {
  model.validate(where + ".model");
  require(normal_neighbours >= 3, "scene normal estimation needs k >= 3", where + ".normal_neighbours",
          "use 10");
  require(viewpoint.allFinite(), "the viewpoint must be finite", where + ".viewpoint",
          "pass the camera centre in the scene frame");
  require(std::isfinite(scene_normal_cluster_deg) && scene_normal_cluster_deg > 0.0 &&
              scene_normal_cluster_deg <= 180.0,
          "the scene normal cluster angle must be in (0, 180] degrees",
          where + ".scene_normal_cluster_deg", "use 30");
  require(std::isfinite(scene_min_cluster_fraction) && scene_min_cluster_fraction >= 0.0 &&
              scene_min_cluster_fraction <= 1.0,
          "the minimum scene normal cluster fraction must be in [0, 1]", where + ".scene_min_cluster_fraction",
          "use 0 (keep every cluster) or 0.2");
  require(reference_point_step >= 1, "the reference point step must be >= 1",
          where + ".reference_point_step", "use 5 (every 5th scene point)");
  require(std::isfinite(peak_ratio) && peak_ratio > 0.0 && peak_ratio <= 1.0,
          "the peak ratio must be in (0, 1]", where + ".peak_ratio", "use 0.8");
  require(max_peaks_per_reference >= 1, "at least one peak per reference point is needed",
          where + ".max_peaks_per_reference", "use 16");
  require(std::isfinite(cluster_translation_ratio) && cluster_translation_ratio > 0.0,
          "the cluster translation ratio must be positive", where + ".cluster_translation_ratio",
          "use 0.1 (x d)");
  require(std::isfinite(cluster_rotation_deg) && cluster_rotation_deg > 0.0 && cluster_rotation_deg <= 180.0,
          "the cluster rotation threshold must be in (0, 180] degrees", where + ".cluster_rotation_deg",
          "use 12");
  require(std::isfinite(suppression_ratio) && suppression_ratio >= 0.0, "the suppression ratio must be >= 0",
          where + ".suppression_ratio", "use 0.1 (x d), or 0 for no suppression");
  require(max_hypotheses >= 1, "the number of hypotheses must be at least 1",
          where + ".max_hypotheses", "use 1 or more (the CLI's --top)");
  require(std::isfinite(icp_max_correspondence_ratio) && std::isfinite(icp_min_correspondence_ratio) &&
              icp_min_correspondence_ratio > 0.0 && icp_min_correspondence_ratio <= icp_max_correspondence_ratio,
          "the ICP correspondence ratios must satisfy 0 < min <= max", where + ".icp_*_correspondence_ratio",
          "use 0.02 and 0.1 (x d)");
  require(std::isfinite(icp_voxel_ratio) && icp_voxel_ratio > 0.0, "the ICP voxel ratio must be positive",
          where + ".icp_voxel_ratio", "use 0.01 (x d)");
  require(icp_max_points >= 6, "ICP needs at least 6 scene points", where + ".icp_max_points", "use 1000");
  require(feature_spread_fraction >= 0.0f && feature_spread_fraction <= 0.5f && alpha_spread_fraction >= 0.0f &&
              alpha_spread_fraction <= 0.5f,
          "the spread fractions must be in [0, 0.5]", where + ".*_spread_fraction",
          "use 0.5 (always the nearer neighbour) or 0 (no spreading)");
  if (crop_box)
    require(!crop_box->isEmpty(), "the crop box is empty (min > max)", where + ".crop_box",
            "give min <= max on every axis");
}

PointCloud preprocess_scene(const PointCloud& scene, const PpfModel& model, const PpfConfig& config,
                            PpfStats& stats, const std::string& where,
                            std::vector<Eigen::Vector3f>* icp_scene) {
  scene.validate(where);
  stats.input_points = scene.size();
  require(!scene.empty(), "the scene has no points", where,
          "pass a cloud or mesh with vertices (or a view with depth)");
  const bool keep_normals = scene.has_normals() && !config.recompute_normals;
  PointCloud cropped;
  cropped.points.reserve(scene.size());
  if (keep_normals) cropped.normals.reserve(scene.size());
  for (size_t i = 0; i < scene.size(); ++i) {
    const Eigen::Vector3f& p = scene.points[i];
    if (!p.allFinite()) continue;
    if (config.crop_box && !config.crop_box->contains(p)) continue;
    if (keep_normals) {
      const Eigen::Vector3f& n = scene.normals[i];
      const float len = n.norm();
      if (!std::isfinite(len) || len < 0.5f) continue;  // a missing normal: drop the point
      cropped.normals.push_back(n / len);
    }
    cropped.points.push_back(p);
  }
  stats.cropped_points = cropped.size();
  require(!cropped.empty(),
          config.crop_box ? "no scene point lies inside the crop box" : "the scene has no finite points",
          where, config.crop_box ? "check the crop box (mm, scene frame)" : "pass a cloud with valid points");
  Eigen::AlignedBox3f box;
  for (const auto& p : cropped.points) box.extend(p);
  const double extent = box.diagonal().norm();
  require(extent >= 0.1 * model.diameter_mm,
          "the scene's extent (" + std::to_string(extent) + " mm) is far smaller than the model's diameter (" +
              std::to_string(model.diameter_mm) + " mm)",
          where, "check that model and scene use the same unit (mm)");
  VoxelSubsampleConfig vc;
  vc.voxel_mm = model.quantisation.distance_step_mm;
  vc.normal_cluster_deg = config.scene_normal_cluster_deg;
  vc.min_cluster_fraction = config.scene_min_cluster_fraction;
  PointCloud sub = voxel_subsample(cropped, vc);
  if (icp_scene != nullptr) {
    PointCloud bare;
    bare.points = cropped.points;
    VoxelSubsampleConfig fine;
    fine.voxel_mm = config.icp_voxel_ratio * model.diameter_mm;
    *icp_scene = voxel_subsample(bare, fine).points;
  }
  if (!sub.has_normals()) {
    geometry::NormalEstimationConfig nc;
    nc.neighbours = config.normal_neighbours;
    geometry::estimate_normals(sub, config.viewpoint, nc);
    stats.normals_estimated = sub.size();
  }
  stats.scene_points = sub.size();
  return sub;
}

namespace {

struct Peak {
  uint32_t reference = 0;  // scene point
  uint32_t model_point = 0;
  int alpha_bin = 0;
  uint32_t votes = 0;
};

// The accumulator of one reference point: per model point a row of S sub-cells per alpha bin, so
// that every vote is one increment. A vote at bin position x (bin b, fraction f = x - b) goes to
// bin b and, when f < low, also to bin b - 1, when f >= high, also to bin b + 1
// (alpha_spread_fraction: low = spread, high = 1 - spread). Which of the three cases a vote is
// only depends on f, so the vote is counted once in the sub-cell of its case, and the bins are
// summed afterwards: bin b = its own S sub-cells + the last sub-cell of bin b - 1 (its "also up"
// votes) + the first sub-cell of bin b + 1 (its "also down" votes), wrapping around. The bin
// counts are exactly those of voting twice (the first version), with half the memory writes,
// which were most of the voting time (docs/pose.md). S = 2 (the halves of a bin) when
// low = high = 0.5, the default; S = 3 ([0, low), [low, high), [high, 1)) otherwise.
using Cell = uint32_t;  // uint16_t measured no faster, and could overflow
struct Accumulator {
  size_t row = 0;  // S x alpha bins
  std::vector<Cell> cells;
  void reset(size_t model_points, size_t row_cells) {
    row = row_cells;
    if (cells.size() != model_points * row) cells.assign(model_points * row, Cell{0});
    else std::fill(cells.begin(), cells.end(), Cell{0});
  }
};

// The model table as the voting reads it, one structure of arrays per detection (8 bytes per
// entry, built in a few milliseconds): alpha_m / step + A in sub-cell units (x S), so that a
// vote's position (alpha_m - alpha_s + pi) / step plus one full turn, always positive, is one
// addition of S (pi - alpha_s) / step; and the entry's accumulator row start (model point x row).
struct VotingTable {
  int sub_cells = 2;  // S
  std::vector<float> alpha_units;
  std::vector<uint32_t> row_start;
  VotingTable(const PpfModel& model, int sub, size_t row)
      : sub_cells(sub), alpha_units(model.entries.size()), row_start(model.entries.size()) {
    const float inv_step = static_cast<float>(model.quantisation.angle_bins) / (2.0f * kPi);
    const auto scale = static_cast<float>(sub == 2 ? 2 : 1);
    for (size_t i = 0; i < model.entries.size(); ++i) {
      // (a + b) x 2 = 2 a + 2 b exactly in floating point: the half-cell position of the S = 2
      // path is exactly twice the bin position of the S = 3 path.
      alpha_units[i] = (model.entries[i].alpha * inv_step + static_cast<float>(model.quantisation.angle_bins)) * scale;
      row_start[i] = static_cast<uint32_t>(model.entries[i].model_point * row);
    }
  }
};

// Votes of one reference point; appends its peaks (highest first) to out.
void vote_reference(const PpfModel& model, const VotingTable& table, const PointCloud& scene,
                    const geometry::KdTree& tree, uint32_t r, const PpfConfig& config, Accumulator& acc,
                    std::vector<geometry::Neighbour>& found, std::vector<Peak>& out, size_t& pairs, size_t& votes) {
  const int A = model.quantisation.angle_bins;
  const auto Af = static_cast<float>(A);
  const int S = table.sub_cells;
  acc.reset(model.points.size(), static_cast<size_t>(S * A));
  Cell* const cells = acc.cells.data();
  const size_t row = acc.row;
  const Eigen::Vector3f& pr = scene.points[r];
  const Eigen::Vector3f& nr = scene.normals[r];
  const Eigen::Isometry3f Ts = canonical_transform(pr, nr);
  tree.radius(pr, static_cast<float>(model.diameter_mm), found);
  const float inv_step = Af / (2.0f * kPi);
  uint32_t keys[16];
  const float spread = config.alpha_spread_fraction;
  const float low = std::min(spread, 0.5f), high = std::max(1.0f - spread, 0.5f);
  const uint32_t* const offsets = model.offsets.data();
  const float* __restrict u = table.alpha_units.data();
  const uint32_t* __restrict start = table.row_start.data();
  for (const geometry::Neighbour& nb : found) {
    if (nb.index == r) continue;
    const Eigen::Vector3f& pj = scene.points[nb.index];
    QuantisedFeature qf;
    if (!quantise(compute_ppf(pr, nr, pj, scene.normals[nb.index]), model.quantisation, qf)) continue;
    ++pairs;
    const float shift = (kPi - planar_angle(Ts, pj)) * inv_step;  // in [0, A)
    const int nk = neighbour_keys(qf, model.quantisation, config.feature_spread_fraction, keys);
    for (int k = 0; k < nk; ++k) {
      const uint32_t first = offsets[keys[k]], last = offsets[keys[k] + 1];
      votes += last - first;
      // Integer selects only: the bin wrap and the sub-cell are 50 / 50 decisions, and as
      // branches (the first version) they were mispredicted on every other vote, which made
      // voting 3.5x slower (docs/pose.md, Performance).
      if (S == 2) {
        const float shift2 = 2.0f * shift;
        for (uint32_t i = first; i < last; ++i) {
          const float y = u[i] + shift2;  // in [A, 5 A): the half-bin position + 2 A
          const int h = std::min(static_cast<int>(y), 6 * A - 1);
          const int c = h - 2 * A * (static_cast<int>(h >= 2 * A) + static_cast<int>(h >= 4 * A));
          ++cells[start[i] + static_cast<uint32_t>(c)];
        }
      } else {
        for (uint32_t i = first; i < last; ++i) {
          const float x = u[i] + shift;  // in [A / 2, 5 A / 2): the bin position + A
          const int unwrapped = std::min(static_cast<int>(x), 3 * A - 1);
          const float frac = x - static_cast<float>(unwrapped);
          const int b = unwrapped - A * (static_cast<int>(unwrapped >= A) + static_cast<int>(unwrapped >= 2 * A));
          const int sub = static_cast<int>(frac >= low) + static_cast<int>(frac >= high);
          ++cells[start[i] + static_cast<uint32_t>(3 * b + sub)];
        }
      }
    }
  }
  // Sum the sub-cells into bins (see Accumulator), written over the first A cells of each row.
  const auto Au = static_cast<size_t>(A);
  const auto Su = static_cast<size_t>(S);
  uint32_t best = 0;
  std::array<Cell, 360> bins;  // angle_bins <= 360 (PpfQuantisation::validate)
  for (size_t m = 0; m < model.points.size(); ++m) {
    Cell* c = cells + m * row;
    for (size_t b = 0; b < Au; ++b) {
      Cell sum = c[(b * Su + row - 1) % row] + c[(b * Su + Su) % row];
      for (size_t j = 0; j < Su; ++j) sum += c[b * Su + j];
      bins[b] = sum;
      best = std::max<uint32_t>(best, sum);
    }
    std::copy(bins.begin(), bins.begin() + static_cast<std::ptrdiff_t>(Au), c);
  }
  if (best == 0) return;
  const auto threshold = static_cast<uint32_t>(std::ceil(config.peak_ratio * best));
  const size_t first_peak = out.size();
  for (size_t m = 0; m < model.points.size(); ++m) {
    const Cell* c = cells + m * row;
    for (size_t b = 0; b < Au; ++b)
      if (c[b] >= threshold && c[b] > 0) out.push_back({r, static_cast<uint32_t>(m), static_cast<int>(b), c[b]});
  }
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first_peak), out.end(),
                   [](const Peak& a, const Peak& b) { return a.votes > b.votes; });
  const size_t cap = first_peak + static_cast<size_t>(config.max_peaks_per_reference);
  if (out.size() > cap) out.resize(cap);
}

}  // namespace

PpfDetection detect(const PpfModel& model, const PointCloud& scene, const PpfConfig& config,
                    const std::string& where) {
  config.validate("PPF config");
  require(!model.points.empty() && model.offsets.size() == model.quantisation.key_count() + 1ull,
          "the PPF model is empty or inconsistent", "model", "train the model first");
  PpfDetection det;
  auto t0 = std::chrono::steady_clock::now();
  det.scene = preprocess_scene(scene, model, config, det.stats, where,
                               config.refine_icp ? &det.icp_scene : nullptr);
  const PointCloud& s = det.scene;
  const geometry::KdTree tree(s.points);
  det.stats.preprocess_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const auto step = static_cast<size_t>(config.reference_point_step);
  const size_t num_refs = (s.size() + step - 1) / step;
  det.stats.reference_points = num_refs;
  std::vector<std::vector<Peak>> peaks(num_refs);
  std::vector<size_t> pair_counts(num_refs, 0), vote_counts(num_refs, 0);
  // S = 2 sub-cells per alpha bin when every vote also goes to the nearer neighbour (spread 0.5),
  // else 3 (see Accumulator).
  const int sub_cells = config.alpha_spread_fraction == 0.5f ? 2 : 3;
  const VotingTable table(model, sub_cells, static_cast<size_t>(sub_cells * model.quantisation.angle_bins));
  struct Scratch {
    Accumulator acc;
    std::vector<geometry::Neighbour> found;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, num_refs, 8), [&](const tbb::blocked_range<size_t>& range) {
    Scratch& sc = scratch.local();
    for (size_t i = range.begin(); i < range.end(); ++i)
      vote_reference(model, table, s, tree, static_cast<uint32_t>(i * step), config, sc.acc, sc.found, peaks[i],
                     pair_counts[i], vote_counts[i]);
  });
  std::vector<VotedPose> poses;
  for (size_t i = 0; i < num_refs; ++i) {
    det.stats.pairs += pair_counts[i];
    det.stats.votes += vote_counts[i];
    for (const Peak& p : peaks[i]) {
      const Eigen::Isometry3f Ts = canonical_transform(s.points[p.reference], s.normals[p.reference]);
      const Eigen::Isometry3f Tm = canonical_transform(model.points[p.model_point], model.normals[p.model_point]);
      const float alpha = alpha_bin_centre(p.alpha_bin, model.quantisation.angle_bins);
      const Eigen::Isometry3f T = Ts.inverse() * Eigen::AngleAxisf(alpha, Eigen::Vector3f::UnitX()) * Tm;
      VotedPose vp;
      vp.T_scene_model = T.cast<double>();
      vp.votes = static_cast<float>(p.votes);
      poses.push_back(vp);
    }
  }
  det.stats.voted_poses = poses.size();
  det.stats.voting_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  PoseClusteringConfig cc;
  cc.max_translation_mm = config.cluster_translation_ratio * model.diameter_mm;
  cc.max_rotation_deg = config.cluster_rotation_deg;
  std::vector<PoseCluster> clusters = cluster_poses(poses, model.centroid.cast<double>(), cc);
  det.stats.clusters = clusters.size();
  {
    // Non-maximum suppression by model centre, in score order (clusters are sorted).
    const double min_sq = std::pow(config.suppression_ratio * model.diameter_mm, 2);
    const Eigen::Vector3d centre = model.centroid.cast<double>();
    std::vector<PoseCluster> kept;
    std::vector<Eigen::Vector3d> centres;
    for (const PoseCluster& c : clusters) {
      if (kept.size() >= static_cast<size_t>(config.max_hypotheses)) break;
      const Eigen::Vector3d x = c.T_scene_model * centre;
      bool suppressed = false;
      for (const auto& y : centres) suppressed |= (x - y).squaredNorm() < min_sq;
      if (suppressed) continue;
      kept.push_back(c);
      centres.push_back(x);
    }
    clusters = std::move(kept);
  }
  det.stats.clustering_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  det.hypotheses.resize(clusters.size());
  IcpConfig icp = config.icp;
  icp.max_correspondence_mm = config.icp_max_correspondence_ratio * model.diameter_mm;
  icp.min_correspondence_mm = config.icp_min_correspondence_ratio * model.diameter_mm;
  std::unique_ptr<geometry::KdTree> icp_tree, model_tree;
  if (config.refine_icp && !det.icp_scene.empty() && !model.icp_points.empty()) {
    icp_tree = std::make_unique<geometry::KdTree>(det.icp_scene);
    model_tree = std::make_unique<geometry::KdTree>(model.icp_points);
  }
  tbb::parallel_for(size_t{0}, clusters.size(), [&](size_t k) {
    PoseHypothesis& h = det.hypotheses[k];
    h.T_unrefined = clusters[k].T_scene_model;
    h.T_scene_model = h.T_unrefined;
    h.score = clusters[k].score;
    h.votes = clusters[k].best_votes;
    h.cluster_size = clusters[k].size;
    if (!icp_tree) return;
    // The scene points within reach of the model under this pose, evenly strided.
    std::vector<geometry::Neighbour> near;
    const Eigen::Vector3f c = (h.T_unrefined * model.centroid.cast<double>()).cast<float>();
    icp_tree->radius(c, static_cast<float>(model.radius_mm + icp.max_correspondence_mm), near);
    std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
    const size_t stride = std::max<size_t>(1, (near.size() + static_cast<size_t>(config.icp_max_points) - 1) /
                                                  static_cast<size_t>(config.icp_max_points));
    std::vector<Eigen::Vector3f> pts;
    for (size_t i = 0; i < near.size(); i += stride) pts.push_back(det.icp_scene[near[i].index]);
    h.icp = refine_point_to_plane(pts, *model_tree, model.icp_normals, h.T_unrefined, icp);
    h.T_scene_model = h.icp.T_scene_model;
    h.refined = true;
  });
  det.stats.icp_s = seconds_since(t0);
  spdlog::debug("ppf: {} scene points, {} references, {} pairs, {} poses, {} clusters; "
                "{:.3f} s preprocess, {:.3f} s voting, {:.3f} s clustering, {:.3f} s ICP",
                det.stats.scene_points, det.stats.reference_points, det.stats.pairs, det.stats.voted_poses,
                det.stats.clusters, det.stats.preprocess_s, det.stats.voting_s, det.stats.clustering_s,
                det.stats.icp_s);
  return det;
}

}  // namespace binfuse::pose
