// stereo::train_inlier_model (the training loop of SPEC §4 behind train-inlier-model and
// bench-recon) on Middlebury-style folders written here: a random-dot pair with a known constant
// disparity whose right image has a band of unrelated noise (no true match: outliers). Checked
// against the pipeline's documented pieces assembled by hand, against what the construction
// implies (share of inliers, confident pixels are inliers), and for its errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/stereo/inlier_training.h"
#include "binfuse/stereo/sgbm_matcher.h"
#include "binfuse/stereo/sparsification.h"
#include "stereo_test_util.h"
#include "test_support.h"

namespace binfuse::stereo {
namespace {

constexpr int kWidth = 200, kHeight = 120, kDisparity = 12, kNoiseFirst = 120, kNoiseLast = 159;

// im2 (left), im6 (right: x_r = x_l - d), disp2 (d x 4, 8 bit) in dir. Right columns
// [kNoiseFirst, kNoiseLast] are independent noise, so the left pixels that look there
// (x_l = x_r + d) have no true match.
void write_pair(const std::filesystem::path& dir, unsigned seed) {
  std::filesystem::create_directories(dir);
  const GrayImage left = test::random_image(kWidth, kHeight, seed);
  const GrayImage noise = test::random_image(kWidth, kHeight, seed + 1000);
  GrayImage right(kHeight, kWidth);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      right(y, x) = (x >= kNoiseFirst && x <= kNoiseLast) ? noise(y, x) : left(y, std::min(x + kDisparity, kWidth - 1));
  const cv::Mat disp(kHeight, kWidth, CV_8UC1, cv::Scalar(4 * kDisparity));
  ASSERT_TRUE(cv::imwrite((dir / "im2.png").string(), left));
  ASSERT_TRUE(cv::imwrite((dir / "im6.png").string(), right));
  ASSERT_TRUE(cv::imwrite((dir / "disp2.png").string(), disp));
}

class InlierTrainingTest : public ::testing::Test {
 protected:
  void SetUp() override { write_pair(dir_ / "pair", 5); }
  InlierTrainingConfig config() const {
    InlierTrainingConfig c;
    c.inputs = {dir_ / "pair"};
    c.middlebury_max_shift = 31;
    return c;
  }
  test::TempDir dir_;
};

TEST_F(InlierTrainingTest, EqualsThePipelineAssembledByHand) {
  const InlierTraining t = train_inlier_model(config());
  // By hand: SGBM shifts over [0, 31], confidence, |shift error| against disp2 / 4, one histogram.
  const GrayImage left = io::read_gray_image(dir_ / "pair" / "im2.png");
  const GrayImage right = io::read_gray_image(dir_ / "pair" / "im6.png");
  const FloatImage shifts = sgbm_shifts(left, right, ShiftRange{0, 31});
  const auto maps = compute_confidence(left, right, shifts, ShiftRange{0, 31}, ConfidenceConfig{});
  FloatImage truth(kHeight, kWidth, static_cast<float>(kDisparity));
  InlierHistogram h;
  h.add_view(maps.confidence, shift_error(shifts, truth));
  const InlierModel expected = InlierModel::train(h, "by hand");
  EXPECT_EQ(t.views, 1u);
  ASSERT_EQ(t.inputs.size(), 1u);
  EXPECT_EQ(t.inputs[0].views, 1u);
  EXPECT_EQ(t.labelled_pixels, h.total());
  EXPECT_EQ(t.model.prior_inlier(), expected.prior_inlier());
  EXPECT_EQ(t.model.p_confidence_given_inlier(), expected.p_confidence_given_inlier());
  EXPECT_EQ(t.model.p_confidence_given_outlier(), expected.p_confidence_given_outlier());
  EXPECT_NE(t.model.trained_on().find("pair (1 views)"), std::string::npos) << t.model.trained_on();
  EXPECT_NE(t.model.trained_on().find("window 7 px"), std::string::npos) << t.model.trained_on();
}

TEST_F(InlierTrainingTest, LearnsWhatTheConstructionImplies) {
  const InlierTraining t = train_inlier_model(config());
  // Left columns [kNoiseFirst + d, kNoiseLast + d] (40 of the 200) have no true match; SGBM
  // leaves the first d columns without a shift. So the share of inliers among the labelled
  // pixels is about (200 - 12 - 40) / (200 - 12) = 0.79; the noise band's chance matches within
  // 1 px (3 of 32 shifts) and SGBM's own rejections move it by a few points.
  EXPECT_GT(t.model.prior_inlier(), 0.70);
  EXPECT_LT(t.model.prior_inlier(), 0.92);
  EXPECT_GT(t.labelled_pixels, static_cast<uint64_t>(0.5 * kWidth * kHeight));
  EXPECT_LE(t.labelled_pixels, static_cast<uint64_t>(kWidth * kHeight));
  // A confident pixel (exact random-dot match) is an inlier, an unconfident one likely not.
  EXPECT_GT(t.model.probability(0.95), 0.95);
  EXPECT_LT(t.model.probability(0.05), t.model.prior_inlier());
}

TEST_F(InlierTrainingTest, InputsPoolIntoOneHistogram) {
  InlierTrainingConfig c = config();
  const InlierTraining one = train_inlier_model(c);
  std::filesystem::copy(dir_ / "pair", dir_ / "copy");
  c.inputs.push_back(dir_ / "copy");
  const InlierTraining two = train_inlier_model(c);
  // The same pair twice: twice the pixels, the same densities and prior.
  EXPECT_EQ(two.views, 2u);
  EXPECT_EQ(two.labelled_pixels, 2 * one.labelled_pixels);
  EXPECT_DOUBLE_EQ(two.model.prior_inlier(), one.model.prior_inlier());
  // Add-one smoothing, p_b = (n_b + 1) / (N + B), weighs half as much with twice the counts: the
  // densities differ by at most B / N (N inliers, B bins), and both are far from uniform.
  const double n_inliers = one.model.prior_inlier() * static_cast<double>(one.labelled_pixels);
  const double bound = one.model.bins() / n_inliers;
  for (int b = 0; b < one.model.bins(); ++b)
    EXPECT_NEAR(two.model.p_confidence_given_inlier()[static_cast<size_t>(b)],
                one.model.p_confidence_given_inlier()[static_cast<size_t>(b)], bound)
        << b;
  EXPECT_GT(one.model.p_confidence_given_inlier().back(), 0.5);
}

TEST_F(InlierTrainingTest, BadInputNamesTheFolderOrTheField) {
  InlierTrainingConfig c = config();
  c.inputs = {dir_.path()};  // neither a ROBI scene nor a Middlebury pair
  try {
    train_inlier_model(c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), dir_.path().string());
    EXPECT_NE(e.problem().find("neither a ROBI scene"), std::string::npos) << e.what();
  }
  c.inputs.clear();
  try {
    train_inlier_model(c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "InlierTrainingConfig::inputs");
  }
  c = config();
  c.middlebury_max_shift = 0;
  try {
    train_inlier_model(c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "InlierTrainingConfig::middlebury_max_shift");
  }
  EXPECT_EQ(truth_depth_from_string("sprayed", "x"), TruthDepth::sprayed);
  EXPECT_EQ(to_string(truth_depth_from_string("auto", "x")), "auto");
  EXPECT_THROW(truth_depth_from_string("both", "x"), Error);
}

}  // namespace
}  // namespace binfuse::stereo
