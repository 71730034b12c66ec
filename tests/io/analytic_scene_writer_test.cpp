// io/analytic_scene_writer: the raw depth's noise model against its definition (no noise and no
// outliers: the truth; only outliers: within +- the range, every pixel moved; only noise: the
// measured std is noise_mm (z / 450)^2), the config's checks, and the written scene read back.
#include "binfuse/io/analytic_scene_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/io/robi.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(AnalyticSceneWriter, RawDepthNoiseModel) {
  DepthImage exact(200, 200, 900.0f);  // z = 900 mm: the std is noise_mm x (900 / 450)^2 = 4 noise_mm
  exact(0, 0) = 0.0f;                  // no depth stays no depth
  AnalyticSceneConfig c;
  c.noise_mm = 0.0;
  c.outlier_fraction = 0.0;
  EXPECT_EQ(cv::norm(analytic_raw_depth(exact, c, 0), exact, cv::NORM_INF), 0.0);

  c.outlier_fraction = 1.0;  // every pixel an outlier within +- 20 mm
  const DepthImage outliers = analytic_raw_depth(exact, c, 0);
  EXPECT_EQ(outliers(0, 0), 0.0f);
  double lo = 1e9, hi = -1e9;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 200; ++u)
      if (v + u > 0) lo = std::min(lo, double(outliers(v, u)) - 900.0), hi = std::max(hi, double(outliers(v, u)) - 900.0);
  EXPECT_GE(lo, -20.0);
  EXPECT_LE(hi, 20.0);
  EXPECT_LT(lo, -19.0);  // uniform over the range: 40,000 samples reach its ends
  EXPECT_GT(hi, 19.0);

  c.outlier_fraction = 0.0;
  c.noise_mm = 0.25;  // std 1 mm at 900 mm
  const DepthImage noisy = analytic_raw_depth(exact, c, 3);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 200; ++u)
      if (v + u > 0) {
        const double e = double(noisy(v, u)) - 900.0;
        sum += e, sum2 += e * e, ++n;
      }
  EXPECT_NEAR(sum / n, 0.0, 0.02);                  // 5 standard errors of the mean (1 / 200)
  EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.02);      // std 1 mm, within about 5 standard errors
  // Deterministic for (seed, view); another view or seed draws other noise.
  EXPECT_EQ(cv::norm(noisy, analytic_raw_depth(exact, c, 3), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(noisy, analytic_raw_depth(exact, c, 4), cv::NORM_INF), 0.0);
  c.seed = 2;
  EXPECT_GT(cv::norm(noisy, analytic_raw_depth(exact, c, 3), cv::NORM_INF), 0.0);
}

TEST(AnalyticSceneWriter, ConfigErrorsNameTheField) {
  const auto where = [](AnalyticSceneConfig c) {
    try {
      c.validate();
    } catch (const Error& e) {
      return e.where();
    }
    return std::string("accepted");
  };
  AnalyticSceneConfig c;
  EXPECT_EQ(where(c), "accepted");
  c.views = 0;
  EXPECT_EQ(where(c), "views");
  c = {};
  c.scale = 1.5;
  EXPECT_EQ(where(c), "scale");
  c = {};
  c.noise_mm = -0.1;
  EXPECT_EQ(where(c), "noise_mm");
  c = {};
  c.outlier_fraction = 1.01;
  EXPECT_EQ(where(c), "outlier_fraction");
  c = {};
  c.distance_mm = 100.0;
  EXPECT_EQ(where(c), "distance_mm");
  // F11 (docs/reliability.md): a negative range was accepted (and acted as its absolute value).
  for (const double range : {-20.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    c = {};
    c.outlier_range_mm = range;
    EXPECT_EQ(where(c), "outlier_range_mm") << range;
  }
  c = {};
  c.outlier_range_mm = -20.0;
  try {
    c.validate();
    ADD_FAILURE() << "-20 mm was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "the outlier range must be a number of mm >= 0 (it is -20)");
  }
  c.outlier_range_mm = 0.0;  // outliers at the true depth: useless, not wrong
  EXPECT_EQ(where(c), "accepted");
}

TEST(AnalyticSceneWriter, WrittenSceneHoldsTheExactAndTheRawDepth) {
  test::TempDir tmp;
  AnalyticSceneConfig c;
  c.views = 3;
  c.scale = 0.125;  // 160 x 128
  const AnalyticSceneWritten w = write_analytic_scene(tmp.path(), c);
  EXPECT_EQ(w.views, 3u);
  EXPECT_EQ(w.rig.left.width, 160);
  EXPECT_EQ(w.scene_dir, read_robi_scene(tmp / "Analytic/Scene_1").scene_dir);
  const RobiScene s = read_robi_scene(w.scene_dir);
  ASSERT_EQ(s.views.size(), 3u);
  EXPECT_EQ(s.objects.size(), 6u);  // demo_bin: 3 spheres and 3 boxes (ids 1..6), the bin is no object
  const auto poses = dome_poses(3, {0, 0, 0}, c.distance_mm, 45.0);
  const DepthImage exact = AnalyticScene::demo_bin().render_depth(w.rig.left, poses[1]);
  // Stored in units of depth_unit_mm: equal to the render up to half a unit.
  EXPECT_LE(cv::norm(s.load_gt_depth(1), exact, cv::NORM_INF), w.rig.depth_unit_mm / 2 + 1e-4);
  EXPECT_LE(cv::norm(s.load_depth(1), analytic_raw_depth(exact, c, 1), cv::NORM_INF), w.rig.depth_unit_mm / 2 + 1e-4);
  EXPECT_THROW(write_analytic_scene(tmp.path(), c), Error);  // exists, no overwrite
  c.overwrite = true;
  EXPECT_NO_THROW(write_analytic_scene(tmp.path(), c));
}

}  // namespace
}  // namespace binfuse::io
