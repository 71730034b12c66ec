// Photometric confidence (SPEC §3) on a 1280x1024 pattern pair over the view's shift range, 2
// threads, beside OpenCV StereoSGBM (MODE_SGBM, same range) on the same pair (issue 4,
// "Performance"), and a memory ceiling: one streaming pass over the image pair per shift.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "binfuse/core/parallel.h"
#include "binfuse/stereo/confidence.h"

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

}  // namespace

BENCHMARK_MAIN();
