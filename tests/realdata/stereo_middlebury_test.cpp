// Confidence measures on real passive stereo (Middlebury 2003 cones and teddy, quarter size) with
// a raw disparity from OpenCV StereoSGBM (no uniqueness / left-right filtering, so it has errors
// to find), ground truth disp2.png / 4, error threshold 1 px (issue 4, item 5). Prints the table
// that docs/confidence.md reports.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/io/depth_png.h"
#include "binfuse/stereo/confidence.h"
#include "binfuse/stereo/sgbm_matcher.h"
#include "binfuse/stereo/sparsification.h"
#include "test_support.h"

namespace binfuse::stereo {
namespace {

struct Pair {
  GrayImage left, right;
  FloatImage truth;  // GT shifts (px), NaN unknown
};

Pair load(const std::string& name) {
  const auto dir = binfuse::test::shared_data() / "stereo/middlebury2003" / name;
  Pair p;
  // The CLI's reader (colour -> grey with BT.601 weights), so that the numbers equal those of
  // `binfuse confidence` in docs/confidence.md.
  p.left = io::read_gray_image(dir / "im2.png");
  p.right = io::read_gray_image(dir / "im6.png");
  p.truth = shifts_from_disparity(cv::imread((dir / "disp2.png").string(), cv::IMREAD_UNCHANGED),
                                  0.25, 1);
  return p;
}

ConfidenceEvaluation run(const Pair& p, double sigma, FloatImage* shifts_out = nullptr) {
  // The same range for SGBM and the confidence, as `binfuse confidence --match-sgbm
  // --min-shift 0 --max-shift 63` does (docs/confidence.md).
  const ShiftRange range{0, 63};
  const FloatImage shifts = sgbm_shifts(p.left, p.right, range);
  ConfidenceConfig config;
  config.mlm_sigma = sigma;
  config.left_right_baseline = true;
  const auto maps = compute_confidence(p.left, p.right, shifts, range, config);
  if (shifts_out) *shifts_out = shifts;
  return evaluate_confidence_maps(maps, shifts, p.truth, SparsificationConfig{});
}

class Middlebury : public ::testing::TestWithParam<std::string> {};

TEST_P(Middlebury, ConfidenceAucWellBelowRandomAndBelowNccAlone) {
  BINFUSE_REQUIRE_SHARED_DATA("stereo/middlebury2003/" + GetParam());
  const Pair p = load(GetParam());
  ASSERT_FALSE(p.left.empty());
  const ConfidenceEvaluation e = run(p, ConfidenceConfig{}.mlm_sigma);
  const double conf = e.measure("confidence").sparsification.curve.auc;
  const double ncc = e.measure("ncc").sparsification.curve.auc;
  const double lrc = e.measure("left_right").sparsification.curve.auc;
  const double mlm = e.measure("mlm").sparsification.curve.auc;
  std::printf("| %s | %ld | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.3f |\n", GetParam().c_str(),
              e.pixels, e.error_rate, conf, mlm, ncc, lrc, e.optimal_auc,
              e.measure("confidence").relation.spearman);
  EXPECT_GT(e.pixels, 100000);
  EXPECT_LT(conf, 0.7 * e.error_rate);
  EXPECT_LT(conf, ncc);
  // Sigma sweep (informative; docs/confidence.md).
  for (double sigma : {0.05, 0.1, 0.2, 0.3, 0.5, 1.0}) {
    const ConfidenceEvaluation s = run(p, sigma);
    std::printf("sweep %s sigma %.2f AUC confidence %.4f mlm %.4f\n", GetParam().c_str(), sigma,
                s.measure("confidence").sparsification.curve.auc,
                s.measure("mlm").sparsification.curve.auc);
  }
}

INSTANTIATE_TEST_SUITE_P(ConesTeddy, Middlebury, ::testing::Values("cones", "teddy"));

}  // namespace
}  // namespace binfuse::stereo
