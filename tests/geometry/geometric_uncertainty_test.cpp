// Tests of geometry/geometric_uncertainty: sigma_p on analytic depth maps with known truth.
#include "binfuse/geometry/geometric_uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "geometry/analytic_scene.h"

namespace binfuse::geometry {
namespace {

Camera camera(int w, int h, double f) {
  Camera c;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  c.width = w;
  c.height = h;
  return c;
}

// Depth of the plane n . X = offset behind every pixel.
DepthImage plane_depth(const Camera& cam, const Eigen::Vector3d& n, double offset) {
  DepthImage d(cam.height, cam.width);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      d(y, x) = static_cast<float>(offset / n.dot(test::ray_direction(cam, x, y)));
  return d;
}

bool no_nan(const FloatImage& img) { return cv::checkRange(img, true, nullptr, -1e30, 1e30); }

TEST(GeometricUncertainty, PlaneGivesTheFloor) {
  const Camera cam = camera(80, 60, 400.0);
  const DepthImage d = plane_depth(cam, Eigen::Vector3d(0.2, -0.3, -1.0).normalized(), -500.0);
  GeometricUncertaintyConfig cfg;
  cfg.sigma_min_mm = 1e-3;
  for (const SigmaForm form : {SigmaForm::centered, SigmaForm::paper}) {
    cfg.form = form;
    const auto r = geometric_uncertainty(d, cam, cfg);
    EXPECT_EQ(r.stats.points, 80u * 60u);
    EXPECT_EQ(r.stats.estimated, 80u * 60u);
    EXPECT_EQ(r.stats.window_limited, 0u);
    double max_sigma = 0;
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 80; ++x) max_sigma = std::max(max_sigma, static_cast<double>(r.sigma_mm(y, x)));
    // Float points carry ~3e-5 mm of rounding at 500 mm: sigma stays at the 1e-3 mm floor.
    EXPECT_FLOAT_EQ(static_cast<float>(max_sigma), 1e-3f) << to_string(form);
    EXPECT_EQ(r.stats.floored, r.stats.estimated);
  }
}

TEST(GeometricUncertainty, ParaboloidGivesTheFloor) {
  // z = 400 + 0.004 (x^2 + 2 y^2) over the image: curved, but exactly a quadric in the camera
  // axes; in each point's PCA frame it is nearly one, so residuals stay far below the noise floor.
  const Camera cam = camera(80, 60, 400.0);
  DepthImage d(60, 80);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      // Solve z = 400 + k (X^2 + 2Y^2) along the ray (X = a z, Y = b z) by fixed point iteration.
      const Eigen::Vector3d r = test::ray_direction(cam, x, y);
      double z = 400;
      for (int it = 0; it < 50; ++it) z = 400 + 0.004 * (r.x() * r.x() + 2 * r.y() * r.y()) * z * z;
      d(y, x) = static_cast<float>(z);
    }
  GeometricUncertaintyConfig cfg;
  cfg.sigma_min_mm = 1e-3;
  const auto r = geometric_uncertainty(d, cam, cfg);
  EXPECT_EQ(r.stats.estimated, 80u * 60u);
  double max_sigma = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) max_sigma = std::max(max_sigma, static_cast<double>(r.sigma_mm(y, x)));
  EXPECT_LT(max_sigma, 2e-3);
}

TEST(GeometricUncertainty, LiftedPointStandsOutAndPaperFormFails) {
  const Camera cam = camera(41, 41, 500.0);  // 1 mm pixel footprint at 500 mm
  DepthImage d(41, 41, 500.0f);
  const double h = 2.0;
  d(20, 20) = static_cast<float>(500.0 - h);  // lifted towards the camera
  GeometricUncertaintyConfig cfg;
  cfg.sigma_min_mm = 1e-3;
  const auto c = geometric_uncertainty(d, cam, cfg);
  // eps_p ~ h: the point pulls the fit towards itself by its leverage among the 24 (~0.2 here).
  EXPECT_GT(c.offset_mm(20, 20), 0.7 * h);
  EXPECT_LE(c.offset_mm(20, 20), 1.0 * h + 1e-6);
  const float sigma_p = c.sigma_mm(20, 20);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) {
        EXPECT_GT(sigma_p, c.sigma_mm(20 + dy, 20 + dx));
      }
  EXPECT_GT(sigma_p, 0.7 * h);
  // Far from the lifted point the plane is perfect.
  EXPECT_FLOAT_EQ(c.sigma_mm(5, 5), 1e-3f);

  cfg.form = SigmaForm::paper;
  const auto p = geometric_uncertainty(d, cam, cfg);
  // Eq. 14 as printed: mean eps_i^2 - eps_p^2 < 0 at the outlier (its own eps dominates), so
  // it is clamped to 0 and the outlier gets the floor: the sign problem, handled and counted.
  EXPECT_FLOAT_EQ(p.sigma_mm(20, 20), 1e-3f);
  EXPECT_GE(p.stats.negative_clamped, 1u);
  EXPECT_EQ(c.stats.negative_clamped, 0u);
  EXPECT_TRUE(no_nan(p.sigma_mm));
}

TEST(GeometricUncertainty, PointFormulaByHand) {
  // 3x3 grid plane plus lifted centre; compute sigma independently from its definition with a
  // plain least-squares plane... The quadric of 9 points on a 3x3 grid with the centre lifted by
  // h: the monomials u^2, v^2 take values {0, 1}; the fit leaves residual r_c = h * (1 - lev) at
  // the centre with lev = the centre's leverage. Check the identity centered = mean eps^2 + eps_p^2
  // and paper = mean eps^2 - eps_p^2 exactly, from the returned eps.
  std::vector<Eigen::Vector3d> nb;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) nb.emplace_back(i * 1.0 + 0.1 * j, j * 1.0, 300.0 - (i == 0 && j == 0 ? 1.0 : 0.0) + 0.05 * i * j * j);
  std::vector<double> eps(nb.size());
  const auto centered = point_uncertainty(nb[4], nb, Eigen::Vector3d::Zero(), SigmaForm::centered, 1e-6, eps);
  ASSERT_EQ(centered.status, SurfaceFitStatus::ok);
  double mean_sq = 0, mean = 0;
  for (const double e : eps) {
    mean_sq += e * e / 9.0;
    mean += e / 9.0;
  }
  EXPECT_NEAR(mean, 0.0, 1e-12);  // LS residuals with a constant term sum to zero
  EXPECT_NEAR(centered.offset_mm, eps[4], 1e-12);
  EXPECT_NEAR(centered.variance_mm2, mean_sq + eps[4] * eps[4], 1e-12);
  const auto paper = point_uncertainty(nb[4], nb, Eigen::Vector3d::Zero(), SigmaForm::paper, 1e-6, eps);
  EXPECT_NEAR(paper.variance_mm2, mean_sq - eps[4] * eps[4], 1e-12);
  EXPECT_NEAR(centered.sigma_mm, std::sqrt(centered.variance_mm2), 1e-6);
}

TEST(GeometricUncertainty, GaussianNoiseOnAPlaneIsEstimated) {
  // Known noise std along the viewing direction on a fronto-parallel plane, N = 24: the mean
  // estimated sigma must be within 20% of it.
  const Camera cam = camera(160, 120, 500.0);  // 1 mm footprint
  const double noise = 0.1;
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0.0, noise);
  DepthImage d(120, 160);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) d(y, x) = static_cast<float>(500.0 + g(rng));
  GeometricUncertaintyConfig cfg;
  cfg.sigma_min_mm = 1e-4;
  const auto r = geometric_uncertainty(d, cam, cfg);
  double sum = 0;
  size_t count = 0;
  for (int y = 5; y < 115; ++y)
    for (int x = 5; x < 155; ++x) {
      sum += r.sigma_mm(y, x);
      ++count;
    }
  const double mean_sigma = sum / static_cast<double>(count);
  EXPECT_NEAR(mean_sigma, noise, 0.2 * noise);
  RecordProperty("mean_sigma_over_noise", std::to_string(mean_sigma / noise));
  std::cout << "mean sigma / true noise = " << mean_sigma / noise << "\n";
}

TEST(GeometricUncertainty, DepthDirectionUndoesTheIncidence) {
  // Depth noise of std s on a plane tilted by 60 degrees: the offsets along the normal shrink by
  // |n . r|, so sigma along the normal is ~cos(incidence) times sigma along depth; the "depth"
  // direction divides it back: per pixel, depth / normal = |r_z| / |n . r| with the true normal.
  const Camera cam = camera(160, 120, 500.0);
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, std::sin(M_PI / 3), -std::cos(M_PI / 3));
  DepthImage d = plane_depth(cam, n, -500.0 * std::cos(M_PI / 3));
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.1);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) d(y, x) += static_cast<float>(g(rng));
  GeometricUncertaintyConfig cfg;
  cfg.sigma_min_mm = 1e-4;
  const auto along_normal = geometric_uncertainty(d, cam, cfg);
  cfg.direction = SigmaDirection::depth;
  const auto along_depth = geometric_uncertainty(d, cam, cfg);
  double sum_depth = 0, worst = 0;
  size_t count = 0;
  for (int y = 10; y < 110; ++y)
    for (int x = 10; x < 150; ++x) {
      const Eigen::Vector3d r = test::ray_direction(cam, x, y).normalized();
      const double expected = std::abs(r.z()) / std::abs(n.dot(r));
      worst = std::max(worst, std::abs(along_depth.sigma_mm(y, x) / along_normal.sigma_mm(y, x) / expected - 1.0));
      sum_depth += along_depth.sigma_mm(y, x);
      ++count;
    }
  EXPECT_LT(worst, 0.05);  // the fitted normal is within a few degrees of the true one
  // Along depth the estimate is the depth noise again (same 20% band as on a frontal plane).
  EXPECT_NEAR(sum_depth / static_cast<double>(count), 0.1, 0.02);
  EXPECT_THROW(sigma_direction_from_string("ray", "--direction"), Error);
  GeometricUncertaintyConfig bad;
  bad.max_incidence_deg = 90.0;
  EXPECT_THROW(bad.validate("cfg"), Error);
}

TEST(GeometricUncertainty, BadInputNeverGivesNaN) {
  const Camera cam = camera(100, 80, 300.0);
  DepthImage d(80, 100, 0.0f);
  // Isolated pixels (too few neighbours), a single row (collinear), and a small valid patch.
  d(2, 2) = 400.0f;
  d(77, 97) = 400.0f;
  for (int x = 35; x < 65; ++x) d(40, x) = 400.0f;
  for (int y = 70; y < 78; ++y)
    for (int x = 5; x < 13; ++x) d(y, x) = 350.0f;
  d(10, 80) = std::numeric_limits<float>::quiet_NaN();
  GeometricUncertaintyConfig cfg;
  cfg.max_window_radius_px = 30;  // the row's ends see all of it; the isolated pixels see nothing
  const auto r = geometric_uncertainty(d, cam, cfg);
  EXPECT_TRUE(no_nan(r.sigma_mm));
  EXPECT_TRUE(no_nan(r.offset_mm));
  EXPECT_EQ(r.sigma_mm(2, 2), 0.0f);
  EXPECT_EQ(r.sigma_mm(10, 80), 0.0f);
  EXPECT_EQ(r.sigma_mm(0, 50), 0.0f);
  EXPECT_EQ(r.stats.points, 2u + 30u + 64u);
  EXPECT_EQ(r.stats.too_few_neighbours, 2u);
  EXPECT_EQ(r.stats.degenerate, 30u);  // the row: all 24 neighbours on one line
  for (int x = 35; x < 65; ++x) EXPECT_EQ(r.sigma_mm(40, x), 0.0f);
  EXPECT_EQ(r.stats.estimated, 64u);
  EXPECT_GE(r.sigma_mm(73, 8), static_cast<float>(cfg.sigma_min_mm));
  EXPECT_EQ(r.stats.points, r.stats.estimated + r.stats.too_few_neighbours + r.stats.degenerate +
                                r.stats.ill_conditioned);

  const auto empty = geometric_uncertainty(DepthImage(80, 100, 0.0f), cam);
  EXPECT_EQ(empty.stats.points, 0u);
  EXPECT_EQ(cv::countNonZero(empty.sigma_mm), 0);

  GeometricUncertaintyConfig few;
  few.neighbours = 5;
  EXPECT_THROW(geometric_uncertainty(d, cam, few), Error);
  few.neighbours = 6;
  EXPECT_THROW(geometric_uncertainty(d, cam, few), Error);
  GeometricUncertaintyConfig no_floor;
  no_floor.sigma_min_mm = 0.0;
  EXPECT_THROW(geometric_uncertainty(d, cam, no_floor), Error);
  EXPECT_THROW(geometric_uncertainty(DepthImage(41, 60, 1.0f), cam), Error);
  EXPECT_THROW(sigma_form_from_string("Paper", "--form"), Error);
  EXPECT_EQ(sigma_form_from_string("paper", "--form"), SigmaForm::paper);
}

// F11 (docs/reliability.md): N above the pixels of the largest window (or of the image within it)
// would give no point a sigma; refused naming `where`.neighbours, the count and the most allowed.
TEST(GeometricUncertainty, MoreNeighboursThanTheWindowHoldsAreRefused) {
  GeometricUncertaintyConfig c;
  EXPECT_EQ(c.max_supported_neighbours(160, 128), 65u * 65u);  // the default 65 x 65 window
  EXPECT_EQ(c.max_supported_neighbours(40, 128), 40u * 65u);   // narrower than the window
  c.neighbours = 100000;
  try {
    c.validate("cfg");
    FAIL() << "N = 100000 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "cfg.neighbours");
    EXPECT_EQ(e.problem(), "N = 100000 neighbours cannot be found: the largest kNN window (65 x 65 pixels, radius 32 px) "
                           "holds at most 4225 points, so no point would get a sigma");
    EXPECT_EQ(e.fix(), "use at most 4225 neighbours (the default is 24), or a larger window radius (at most 256 px)");
  }
  c.neighbours = 4225;  // the whole window
  EXPECT_NO_THROW(c.validate("cfg"));
  EXPECT_NO_THROW(c.validate_for_image(160, 128, "cfg"));
  try {
    c.validate_for_image(40, 30, "cfg");  // 40 x 30 pixels in all
    FAIL() << "N = 4225 was accepted for a 40x30 image";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "cfg.neighbours");
    EXPECT_EQ(e.problem(), "N = 4225 neighbours cannot be found in a 40x30 depth image: within the largest kNN window "
                           "(65 x 65 pixels) a point has at most 1200 pixels, so no point would get a sigma");
    EXPECT_EQ(e.fix(), "use at most 1200 neighbours (the default is 24)");
  }
  c.neighbours = 1200;
  EXPECT_NO_THROW(c.validate_for_image(40, 30, "cfg"));
  c.neighbours = 24;
  c.initial_window_radius_px = 1;
  c.max_window_radius_px = 1;  // 3 x 3 = 9 pixels for the default 24 neighbours
  EXPECT_THROW(c.validate("cfg"), Error);
  c.max_window_radius_px = 2;  // 25 pixels
  EXPECT_NO_THROW(c.validate("cfg"));
}

TEST(GeometricUncertainty, SameResultForAnyThreadCountAndBothSearches) {
  const Camera cam = test::ensenso_left_camera(0.125);
  const test::RenderedScene scene = test::render_analytic_scene(cam);
  test::NoiseModel model;
  model.outlier_fraction = 0.02;
  const DepthImage d = test::add_depth_noise(scene, model, 5);
  GeometricUncertaintyResult one, two;
  {
    ThreadLimit limit(1);
    one = geometric_uncertainty(d, cam);
  }
  {
    ThreadLimit limit(2);
    two = geometric_uncertainty(d, cam);
  }
  EXPECT_EQ(cv::norm(one.sigma_mm, two.sigma_mm, cv::NORM_INF), 0.0);
  EXPECT_EQ(one.stats.estimated, two.stats.estimated);
  EXPECT_GT(one.stats.estimated, 15000u);
  // The unorganised path (k-d tree) on the same points gives the same sigma wherever the organised
  // kNN was certified exact.
  const OrganisedCloud cloud = organised_cloud_from_depth(d, cam);
  std::vector<Eigen::Vector3f> pts;
  std::vector<size_t> pixel;
  for (size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.valid[i]) {
      pts.push_back(cloud.points[i]);
      pixel.push_back(i);
    }
  const auto unorganised = geometric_uncertainty(pts, Eigen::Vector3d::Zero());
  size_t differ = 0;
  for (size_t j = 0; j < pts.size(); ++j) {
    const float a = one.sigma_mm(static_cast<int>(pixel[j] / static_cast<size_t>(cam.width)),
                                 static_cast<int>(pixel[j] % static_cast<size_t>(cam.width)));
    if (std::abs(a - unorganised.sigma_mm[j]) > 1e-6f * std::max(1.0f, a)) ++differ;
  }
  EXPECT_LE(differ, one.stats.window_limited);
}

}  // namespace
}  // namespace binfuse::geometry
