// Photometric confidence (SPEC §3) on a 1280x1024 pattern pair over the view's shift range, 2
// threads, beside OpenCV StereoSGBM (MODE_SGBM, same range) on the same pair (issue 4,
// "Performance"), and a memory ceiling: one streaming pass over the image pair per shift.
// Issue 13: the whole PSDF observation of one 1280x1024 view (confidence + inlier probability +
// geometric sigma, what fusion::build_observation computes after reading the files) on an
// analytic active-stereo view, against the 0.25 s budget, with its parts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "binfuse/core/parallel.h"
#include "binfuse/core/stereo_rig.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/inlier_model.h"
#include "geometry/analytic_scene.h"

namespace {

using binfuse::FloatImage;
using binfuse::GrayImage;
namespace stereo = binfuse::stereo;

constexpr int kWidth = 1280, kHeight = 1024, kThreads = 2;
constexpr int kShifts = 192;

struct Pair {
  GrayImage left, right;
  FloatImage shifts;
  stereo::ShiftRange range;
};

// Random dot pattern (dots of about 2.5 px) on a slanted plane with Ensenso-like negative shifts
// (-150 .. -90 px, SPEC §2.1); the right image samples the pattern at x_l = x_r + s.
const Pair& pair() {
  static const Pair p = [] {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const int tw = kWidth + 400;
    cv::Mat_<float> pattern(kHeight, tw, 40.0f);
    for (int i = 0; i < tw * kHeight / 8; ++i) {
      const float cx = u(rng) * float(tw), cy = u(rng) * float(kHeight);
      const int x0 = int(cx), y0 = int(cy);
      for (int y = std::max(0, y0 - 2); y <= std::min(kHeight - 1, y0 + 2); ++y)
        for (int x = std::max(0, x0 - 2); x <= std::min(tw - 1, x0 + 2); ++x) {
          const float d2 = (float(x) - cx) * (float(x) - cx) + (float(y) - cy) * (float(y) - cy);
          pattern(y, x) = std::min(255.0f, pattern(y, x) + 180.0f * std::exp(-d2 / 1.6f));
        }
    }
    Pair out;
    out.left = GrayImage(kHeight, kWidth);
    out.right = GrayImage(kHeight, kWidth);
    out.shifts = FloatImage(kHeight, kWidth);
    std::normal_distribution<float> noise(0.0f, 2.0f);
    const int offset = 200;  // pattern column of image column 0 of the right image
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const float s = -150.0f + 60.0f * float(x + y) / float(kWidth + kHeight);
        out.shifts(y, x) = s;
        out.left(y, x) = cv::saturate_cast<uint8_t>(pattern(y, x + offset) + noise(rng));
      }
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        // x_l = x_r + s(x_l): solve on the plane (s varies slowly, one fixed-point step suffices).
        float xl = float(x) + out.shifts(y, std::clamp(x, 0, kWidth - 1));
        xl = float(x) + -150.0f + 60.0f * (xl + float(y)) / float(kWidth + kHeight);
        const float px = xl + float(offset);
        const int x0 = std::clamp(int(std::floor(px)), 0, tw - 2);
        const float a = px - float(x0);
        out.right(y, x) = cv::saturate_cast<uint8_t>((1 - a) * pattern(y, x0) + a * pattern(y, x0 + 1) + noise(rng));
      }
    const stereo::ShiftRange r = stereo::shift_range_of(out.shifts, 0);
    const int mid = (r.min_shift + r.max_shift) / 2;
    out.range = {mid - kShifts / 2, mid - kShifts / 2 + kShifts - 1};
    return out;
  }();
  return p;
}

void BM_Confidence(benchmark::State& state) {
  const Pair& p = pair();
  binfuse::ThreadLimit limit(kThreads);
  stereo::ConfidenceConfig config;
  for (auto _ : state) {
    auto maps = stereo::compute_confidence(p.left, p.right, p.shifts, p.range, config);
    benchmark::DoNotOptimize(maps.confidence.data);
  }
  state.counters["shifts"] = p.range.count();
  state.counters["ns_per_pixel_shift"] = benchmark::Counter(
      double(kWidth) * kHeight * p.range.count() * double(state.iterations()) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Confidence)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

void BM_StereoSGBM(benchmark::State& state) {
  const Pair& p = pair();
  cv::setNumThreads(kThreads);
  const int b = 7;
  auto sgbm = cv::StereoSGBM::create(p.range.min_shift, (p.range.count() + 15) / 16 * 16, b, 8 * b * b,
                                     32 * b * b, -1, 0, 0, 0, 0, cv::StereoSGBM::MODE_SGBM);
  cv::Mat disparity;
  for (auto _ : state) {
    sgbm->compute(p.left, p.right, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
  state.counters["shifts"] = (p.range.count() + 15) / 16 * 16;
}
BENCHMARK(BM_StereoSGBM)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

// The cost computation alone (no confidence state), single thread: how the time splits.
void BM_NccCostOnlyOneThread(benchmark::State& state) {
  const Pair& p = pair();
  const stereo::NccCost cost(p.left, p.right, p.range, {7});
  stereo::NccCost::Workspace ws;
  std::vector<float> out(16 * kWidth);
  for (auto _ : state) {
    for (int y0 = 0; y0 < kHeight; y0 += 16)
      for (int s = p.range.min_shift; s <= p.range.max_shift; ++s) {
        cost.block_costs(y0, y0 + 16, s, ws, out.data());
        benchmark::DoNotOptimize(out.data());
      }
  }
}
BENCHMARK(BM_NccCostOnlyOneThread)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ConfidenceOneThread(benchmark::State& state) {
  const Pair& p = pair();
  binfuse::ThreadLimit limit(1);
  for (auto _ : state) {
    auto maps = stereo::compute_confidence(p.left, p.right, p.shifts, p.range, {});
    benchmark::DoNotOptimize(maps.confidence.data);
  }
}
BENCHMARK(BM_ConfidenceOneThread)->Unit(benchmark::kMillisecond)->UseRealTime();

// Ceiling: one read of both images per shift and a product per pixel (what any per-shift
// algorithm must at least do), split over the same 2 threads by rows.
void BM_OnePassPerShift(benchmark::State& state) {
  const Pair& p = pair();
  binfuse::ThreadLimit limit(kThreads);
  for (auto _ : state) {
    std::vector<int64_t> acc(kHeight, 0);
    cv::parallel_for_(cv::Range(0, kHeight), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const uint8_t* l = p.left[y];
        const uint8_t* r = p.right[y];
        int64_t a = 0;
        for (int s = 0; s < p.range.count(); ++s) {
          int32_t row = 0;
          for (int x = s; x < kWidth; ++x) row += int32_t{l[x]} * int32_t{r[x - s]};
          a += row;
        }
        acc[static_cast<size_t>(y)] = a;
      }
    }, kThreads);
    benchmark::DoNotOptimize(acc.data());
  }
}
BENCHMARK(BM_OnePassPerShift)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);


// ---- issue 13: the PSDF observation of one full-resolution view -----------------------------

// An analytic active-stereo view: the plane + sphere + box scene of the geometry benchmark
// (tests/geometry/analytic_scene.h) seen by the built-in Ensenso rig, a random-dot pattern
// projected from the middle of the baseline onto the surfaces, both cameras rendering it (each
// its own ray cast, so occlusions are right), the left depth with z^2 noise and 1% outliers.
// Its shifts are the real rig's (-170 .. -80 px), so the confidence spans a view-like range.
struct AnalyticView {
  binfuse::StereoRig rig = binfuse::StereoRig::ensenso_default();
  binfuse::DepthImage depth;
  GrayImage left, right;
};

// Intensity of the projected dot pattern at camera-frame point X (mm, left-camera frame): dots
// of about 2.5 projector pixels on a jittered 4-px grid, from a projector at (B/2, 0, 0) with the
// left camera's focal length.
float pattern_at(const Eigen::Vector3d& X, const binfuse::StereoRig& rig) {
  const double f = rig.left.fx;
  const double u = f * (X.x() - 0.5 * rig.baseline_mm) / X.z(), v = f * X.y() / X.z();
  auto hash = [](int64_t a, int64_t b) {
    uint64_t h = static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(b) * 0xC2B2AE3D27D4EB4Full;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    return static_cast<double>(h >> 40) / static_cast<double>(1ull << 24);
  };
  const double cell = 4.0;
  const auto cu = static_cast<int64_t>(std::floor(u / cell)), cv = static_cast<int64_t>(std::floor(v / cell));
  double value = 40.0;
  for (int64_t j = cv - 1; j <= cv + 1; ++j)
    for (int64_t i = cu - 1; i <= cu + 1; ++i) {
      const double du = u - (static_cast<double>(i) + hash(i, j)) * cell;
      const double dv = v - (static_cast<double>(j) + hash(j, i + 7)) * cell;
      value += 180.0 * std::exp(-(du * du + dv * dv) / 1.6);
    }
  return static_cast<float>(std::min(255.0, value));
}

const AnalyticView& analytic_view() {
  static const AnalyticView view = [] {
    namespace t = binfuse::test;
    AnalyticView v;
    const t::AnalyticScene scene;
    t::NoiseModel noise;
    noise.outlier_fraction = 0.01;
    const t::RenderedScene left_render = t::render_analytic_scene(v.rig.left, scene);
    v.depth = t::add_depth_noise(left_render, noise, 1);
    // The right camera sits at (B, 0, 0) of the left frame: the same scene moved by -B in x.
    t::AnalyticScene moved = scene;
    const Eigen::Vector3d b(v.rig.baseline_mm, 0.0, 0.0);
    moved.plane_offset -= scene.plane_normal.dot(b);
    moved.sphere_centre -= b;
    moved.box_centre -= b;
    const t::RenderedScene right_render = t::render_analytic_scene(v.rig.right, moved);
    std::mt19937 rng(3);
    std::normal_distribution<float> grain(0.0f, 2.0f);
    v.left = GrayImage(kHeight, kWidth, uint8_t{0});
    v.right = GrayImage(kHeight, kWidth, uint8_t{0});
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const double zl = left_render.depth(y, x), zr = right_render.depth(y, x);
        if (zl > 0) {
          const Eigen::Vector3d X = v.rig.left.backproject(x, y, zl);
          v.left(y, x) = cv::saturate_cast<uint8_t>(pattern_at(X, v.rig) + grain(rng));
        }
        if (zr > 0) {
          const Eigen::Vector3d X = v.rig.right.backproject(x, y, zr) + b;
          v.right(y, x) = cv::saturate_cast<uint8_t>(pattern_at(X, v.rig) + grain(rng));
        }
      }
    return v;
  }();
  return view;
}

// What build_observation computes from the loaded view (fusion/observation.cpp; its defaults:
// exact confidence over the view's range, sigma along the depth direction).
struct ObservationMaps {
  stereo::ConfidenceMaps confidence;
  FloatImage pi, sigma;
};
ObservationMaps observe(const AnalyticView& v, const stereo::InlierModel& model,
                        const stereo::ConfidenceConfig& confidence_config) {
  ObservationMaps out;
  const FloatImage shifts = stereo::shifts_from_depth(v.depth, v.rig);
  const stereo::ShiftRange range = stereo::shift_range_of(shifts, confidence_config.shift_margin_px);
  out.confidence = stereo::compute_confidence(v.left, v.right, shifts, range, confidence_config);
  out.pi = model.probability_map(out.confidence.confidence);
  binfuse::geometry::GeometricUncertaintyConfig g;
  g.direction = binfuse::geometry::SigmaDirection::depth;
  out.sigma = binfuse::geometry::geometric_uncertainty(v.depth, v.rig.left, g).sigma_mm;
  return out;
}

// The budget row of issue 13 (<= 0.25 s on 2 cores). Arg 0: exact confidence (the default);
// arg 64: the per-tile shift ranges (an approximation, docs/confidence.md).
void BM_PsdfObservation(benchmark::State& state) {
  const AnalyticView& v = analytic_view();
  const auto model = stereo::InlierModel::builtin_default();
  binfuse::ThreadLimit limit(kThreads);
  stereo::ConfidenceConfig config;
  config.tile_range_width_px = static_cast<int>(state.range(0));
  ObservationMaps maps;
  for (auto _ : state) {
    maps = observe(v, model, config);
    benchmark::DoNotOptimize(maps.sigma.data);
  }
  state.counters["shifts"] = maps.confidence.range.count();
  state.counters["budget_s"] = 0.25;
  state.counters["pixels_with_depth"] = static_cast<double>(maps.confidence.pixels_with_shift);
  // Sanity of the view: a consistent pattern pair gives high confidence on most pixels.
  double sum = 0.0;
  long n = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      if (std::isfinite(maps.confidence.confidence(y, x))) {
        sum += maps.confidence.confidence(y, x);
        ++n;
      }
  state.counters["mean_confidence"] = n ? sum / static_cast<double>(n) : 0.0;
}
BENCHMARK(BM_PsdfObservation)->Arg(0)->Arg(64)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

// Its parts on the same view, 2 threads.
void BM_ObservationConfidence(benchmark::State& state) {
  const AnalyticView& v = analytic_view();
  binfuse::ThreadLimit limit(kThreads);
  const FloatImage shifts = stereo::shifts_from_depth(v.depth, v.rig);
  const stereo::ShiftRange range = stereo::shift_range_of(shifts, 16);
  stereo::ConfidenceConfig config;
  config.tile_range_width_px = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto maps = stereo::compute_confidence(v.left, v.right, shifts, range, config);
    benchmark::DoNotOptimize(maps.confidence.data);
  }
  state.counters["shifts"] = range.count();
}
BENCHMARK(BM_ObservationConfidence)->Arg(0)->Arg(64)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

void BM_ObservationInlierProbability(benchmark::State& state) {
  const AnalyticView& v = analytic_view();
  const auto model = stereo::InlierModel::builtin_default();
  const FloatImage shifts = stereo::shifts_from_depth(v.depth, v.rig);
  const auto maps = stereo::compute_confidence(v.left, v.right, shifts, stereo::shift_range_of(shifts, 16), {});
  for (auto _ : state) {
    FloatImage pi = model.probability_map(maps.confidence);
    benchmark::DoNotOptimize(pi.data);
  }
}
BENCHMARK(BM_ObservationInlierProbability)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_ObservationSigma(benchmark::State& state) {
  const AnalyticView& v = analytic_view();
  binfuse::ThreadLimit limit(kThreads);
  binfuse::geometry::GeometricUncertaintyConfig g;
  g.direction = binfuse::geometry::SigmaDirection::depth;
  for (auto _ : state) {
    auto r = binfuse::geometry::geometric_uncertainty(v.depth, v.rig.left, g);
    benchmark::DoNotOptimize(r.sigma_mm.data);
  }
}
BENCHMARK(BM_ObservationSigma)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
