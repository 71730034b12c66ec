#include "binfuse/sim/projector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/sim/sensor.h"

namespace binfuse::sim {
namespace {

TEST(Projector, PatternStatisticsFollowTheConfiguration) {
  ProjectorConfig c;
  const DotPattern pattern(c, 1083.1);
  EXPECT_NEAR(pattern.cell_rad(), 2.5 / 1083.1, 1e-12);
  // Sample the pattern densely over 200 x 200 cells: the mean equals background + (1 - bg) x
  // density x (integral of a Gaussian dot over its cell = 2 pi sigma^2 / cell^2), within noise.
  double sum = 0;
  int n = 0;
  const double cell = pattern.cell_rad();
  for (int j = 0; j < 800; ++j)
    for (int i = 0; i < 800; ++i) {
      const Eigen::Vector3d p((i + 0.37) * cell / 4, (j + 0.61) * cell / 4, 1.0);
      sum += pattern.value(p, 0.0);
      ++n;
    }
  const double s = c.dot_radius_cells;
  const double expected = c.background_level + (1 - c.background_level) * c.dot_density * 2 * M_PI * s * s;
  EXPECT_NEAR(sum / n, expected, 0.1 * expected);
  // Blurring keeps the mean (energy) but lowers the peak.
  double blurred = 0;
  for (int j = 0; j < 800; ++j)
    for (int i = 0; i < 800; ++i)
      blurred += pattern.value({(i + 0.37) * cell / 4, (j + 0.61) * cell / 4, 1.0}, 0.3 * cell);
  EXPECT_NEAR(blurred / n, sum / n, 0.05 * expected);
  EXPECT_EQ(pattern.value({0, 0, -1}, 0.0), 0.0);  // behind the projector
}

TEST(Sensor, NoiseMatchesShotPlusReadModelAndSaturates) {
  SensorConfig c;
  c.blur_sigma_px = 0.0;
  const double level = 100.0;  // grey values
  FloatImage radiance(200, 200, static_cast<float>(level / c.exposure_dn));
  const GrayImage img = expose(radiance, c, 1.0, 3, 0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  const double expected_sigma = std::sqrt(level / (c.full_well_electrons / 255.0) + c.read_noise_dn * c.read_noise_dn);
  EXPECT_NEAR(mean[0], level, 0.1);
  EXPECT_NEAR(stddev[0], std::sqrt(expected_sigma * expected_sigma + 1.0 / 12.0), 0.1);  // + quantisation
  const GrayImage bright = expose(radiance, c, 10.0, 3, 0);
  EXPECT_EQ(cv::countNonZero(bright == 255), 200 * 200);
  EXPECT_EQ(cv::norm(img, expose(radiance, c, 1.0, 3, 0), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(img, expose(radiance, c, 1.0, 3, 1), cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace binfuse::sim
