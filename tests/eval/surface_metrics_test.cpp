// Reconstruction metrics on constructed cases with known answers (issue 7): a square object
// (label 1, 100 x 100 mm at z = 0) above a bin floor (label 0, z = -30).
#include "binfuse/eval/surface_metrics.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::eval {
namespace {

void add_square(Mesh& m, std::vector<int32_t>& labels, float half, float z, int32_t label) {
  const auto b = static_cast<uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}});
  m.triangles.push_back({b, b + 1, b + 2});
  m.triangles.push_back({b, b + 2, b + 3});
  labels.insert(labels.end(), {label, label});
}

TruthSurface square_truth(double spacing = 0.5) {
  Mesh m;
  std::vector<int32_t> labels;
  add_square(m, labels, 50.0f, 0.0f, 1);
  add_square(m, labels, 150.0f, -30.0f, 0);
  TruthSurface t;
  t.source = "constructed";
  sample_surface(m, labels, spacing, 1, t.samples, t.sample_labels);
  t.samples_drawn = t.samples.size();
  t.object_extent_mm = std::sqrt(2.0) * 100.0;
  t.surface = std::make_unique<ClosestPointSurface>(std::move(m), std::move(labels));
  return t;
}

// A reconstruction: a regular grid of vertices on the square (x, y in [x0, x1]) at height z.
Mesh grid_mesh(float x0, float x1, float z, float step = 0.5f) {
  Mesh m;
  for (float x = x0; x <= x1 + 1e-4f; x += step)
    for (float y = -50.0f; y <= 50.0f + 1e-4f; y += step) m.vertices.emplace_back(x, y, z);
  return m;
}

TEST(SampleSurface, CountAndSpreadFollowTheArea) {
  const TruthSurface t = square_truth(0.5);
  // Only the object (label 1) is sampled: 100 x 100 mm / 0.25 mm^2 = 40000 samples (+-2 rounding).
  EXPECT_NEAR(static_cast<double>(t.samples.size()), 40000.0, 2.0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : t.samples) mean += p.cast<double>();
  mean /= static_cast<double>(t.samples.size());
  EXPECT_NEAR(mean.x(), 0.0, 0.5);
  EXPECT_NEAR(mean.y(), 0.0, 0.5);
  for (int32_t l : t.sample_labels) ASSERT_EQ(l, 1);
}

TEST(SurfaceMetrics, TruthItselfIsPerfect) {
  const TruthSurface t = square_truth();
  Mesh m;
  m.vertices = t.samples;
  const SurfaceMetrics r = evaluate_surface(m, t);
  EXPECT_NEAR(r.mean_distance_mm, 0.0, 1e-5);
  EXPECT_EQ(r.outliers, 0u);
  EXPECT_DOUBLE_EQ(r.completeness_pct, 100.0);
  EXPECT_EQ(r.evaluated_vertices, t.samples.size());
  EXPECT_TRUE(r.warnings.empty());
}

TEST(SurfaceMetrics, ShiftedByOneMillimetreHasMeanOne) {
  const TruthSurface t = square_truth();
  const SurfaceMetrics r = evaluate_surface(grid_mesh(-50, 50, 1.0f), t);
  EXPECT_NEAR(r.mean_distance_mm, 1.0, 1e-5);
  EXPECT_EQ(r.outliers, 0u);
  EXPECT_DOUBLE_EQ(r.completeness_pct, 100.0);
}

TEST(SurfaceMetrics, HalfTheSurfaceMissingHalvesCompleteness) {
  const TruthSurface t = square_truth();
  // Vertices cover x in [-50, 0] at z = 0; samples up to 2 mm beyond the cut are reached as well:
  // expected fraction (50 + 2) / 100 of the area.
  const SurfaceMetrics r = evaluate_surface(grid_mesh(-50, 0, 0.0f), t);
  EXPECT_NEAR(r.completeness_pct, 52.0, 0.6);
  EXPECT_NEAR(r.mean_distance_mm, 0.0, 1e-5);
}

TEST(SurfaceMetrics, FarTrianglesAreOutliersAndLeaveTheMeanAlone) {
  const TruthSurface t = square_truth();
  Mesh m = grid_mesh(-50, 50, 1.0f);
  const size_t good = m.vertices.size();
  // 500 vertices 10 mm above the object: closest truth is the object, distance 10 > 2 mm.
  for (int k = 0; k < 500; ++k) m.vertices.emplace_back(-40.0f + 0.1f * static_cast<float>(k), 0.0f, 10.0f);
  const SurfaceMetrics r = evaluate_surface(m, t);
  EXPECT_EQ(r.outliers, 500u);
  EXPECT_EQ(r.inliers, good);
  EXPECT_NEAR(r.mean_distance_mm, 1.0, 1e-5);
  EXPECT_NEAR(r.outlier_pct, 100.0 * 500.0 / static_cast<double>(t.samples.size()), 1e-9);
  EXPECT_NEAR(r.outlier_pct_of_vertices, 100.0 * 500.0 / static_cast<double>(good + 500), 1e-9);
}

TEST(SurfaceMetrics, BinVerticesAreNotEvaluated) {
  const TruthSurface t = square_truth();
  Mesh m = grid_mesh(-50, 50, 0.0f);
  const size_t object_vertices = m.vertices.size();
  // Vertices on the bin floor outside the object's footprint, and 5 mm above the floor there.
  for (int k = 0; k < 300; ++k) m.vertices.emplace_back(100.0f, -100.0f + static_cast<float>(k) * 0.5f, -30.0f);
  for (int k = 0; k < 200; ++k) m.vertices.emplace_back(120.0f, static_cast<float>(k) * 0.5f, -25.0f);
  const SurfaceMetrics r = evaluate_surface(m, t);
  EXPECT_EQ(r.bin_vertices, 500u);
  EXPECT_EQ(r.evaluated_vertices, object_vertices);
  EXPECT_EQ(r.outliers, 0u);
}

TEST(SurfaceMetrics, BadInputIsRefusedWithTheMeshNamed) {
  const TruthSurface t = square_truth();
  try {
    evaluate_surface(Mesh{}, t, {}, "empty.ply");
    FAIL() << "an empty mesh was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.ply"), std::string::npos) << e.what();
  }
  Mesh nan = grid_mesh(-50, 50, 0.0f);
  nan.vertices[7].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(evaluate_surface(nan, t, {}, "nan.ply"), Error);
  TruthSurface none;
  EXPECT_THROW(evaluate_surface(grid_mesh(-50, 50, 0.0f), none), Error);
}

TEST(SurfaceMetrics, WarnsForAMeshInMetres) {
  const TruthSurface t = square_truth();
  Mesh m = grid_mesh(-50, 50, 0.0f);
  for (auto& v : m.vertices) v *= 0.001f;
  const SurfaceMetrics r = evaluate_surface(m, t, {}, "metres.ply");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("units"), std::string::npos);
}

}  // namespace
}  // namespace binfuse::eval

namespace binfuse::eval {
namespace {

TEST(SurfaceMetrics, JsonRoundTripKeepsEveryCountAndNaN) {
  SurfaceMetrics m;
  m.reconstructed_vertices = 11, m.evaluated_vertices = 9, m.bin_vertices = 2, m.inliers = 7, m.outliers = 2;
  m.truth_samples = 40, m.truth_samples_reached = 30;
  m.mean_distance_mm = std::nan(""), m.outlier_pct = 5.0, m.outlier_pct_of_vertices = 2.0 / 9.0 * 100.0;
  m.completeness_pct = 75.0, m.seconds = 0.25, m.warnings = {"w"};
  const SurfaceMetrics r = SurfaceMetrics::from_json(m.to_json());
  EXPECT_TRUE(std::isnan(r.mean_distance_mm));
  EXPECT_EQ(r.reconstructed_vertices, 11u);
  EXPECT_EQ(r.evaluated_vertices, 9u);
  EXPECT_EQ(r.bin_vertices, 2u);
  EXPECT_EQ(r.inliers, 7u);
  EXPECT_EQ(r.outliers, 2u);
  EXPECT_EQ(r.truth_samples, 40u);
  EXPECT_EQ(r.truth_samples_reached, 30u);
  EXPECT_DOUBLE_EQ(r.outlier_pct, 5.0);
  EXPECT_DOUBLE_EQ(r.outlier_pct_of_vertices, 2.0 / 9.0 * 100.0);
  EXPECT_DOUBLE_EQ(r.completeness_pct, 75.0);
  EXPECT_EQ(r.warnings, std::vector<std::string>{"w"});
  nlohmann::json broken = m.to_json();
  broken.erase("inliers");
  EXPECT_THROW(SurfaceMetrics::from_json(broken), Error);
}

}  // namespace
}  // namespace binfuse::eval

namespace binfuse::eval {
namespace {

// Two instances: object 1 the 100 x 100 mm square at the origin, object `second` (2 unless given)
// a 40 x 40 mm square centred at x = 200 (both at z = 0), the bin floor below (label 0).
TruthSurface two_instance_truth(int32_t second = 2) {
  Mesh m;
  std::vector<int32_t> labels;
  add_square(m, labels, 50.0f, 0.0f, 1);
  const auto b = static_cast<uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {{180, -20, 0}, {220, -20, 0}, {220, 20, 0}, {180, 20, 0}});
  m.triangles.push_back({b, b + 1, b + 2});
  m.triangles.push_back({b, b + 2, b + 3});
  labels.insert(labels.end(), {second, second});
  add_square(m, labels, 400.0f, -30.0f, 0);
  TruthSurface t;
  t.source = "constructed";
  sample_surface(m, labels, 0.5, 1, t.samples, t.sample_labels);
  t.samples_drawn = t.samples.size();
  t.object_extent_mm = 250.0;
  t.surface = std::make_unique<ClosestPointSurface>(std::move(m), std::move(labels));
  return t;
}

TEST(SurfaceMetrics, PerInstanceNumbersFollowEachInstanceAndAddUpToTheScene) {
  const TruthSurface t = two_instance_truth();
  // Instance 1 whole, 1 mm above; instance 2: x in [180, 200] only, 0.5 mm above, and 100
  // vertices 6 mm above its centre (outliers of instance 2).
  Mesh m = grid_mesh(-50, 50, 1.0f);
  for (float x = 180.0f; x <= 200.0f + 1e-4f; x += 0.5f)
    for (float y = -20.0f; y <= 20.0f + 1e-4f; y += 0.5f) m.vertices.emplace_back(x, y, 0.5f);
  for (int k = 0; k < 100; ++k) m.vertices.emplace_back(195.0f + 0.1f * static_cast<float>(k), 0.0f, 6.0f);
  const SurfaceMetrics r = evaluate_surface(m, t);
  ASSERT_EQ(r.instances.size(), 2u);
  const InstanceMetrics& one = r.instances[0];
  const InstanceMetrics& two = r.instances[1];
  EXPECT_EQ(one.label, 1);
  EXPECT_EQ(two.label, 2);
  // Samples: 16 per mm^2 of each square's area (+-2 rounding per triangle).
  EXPECT_NEAR(static_cast<double>(one.truth_samples), 40000.0, 4.0);
  EXPECT_NEAR(static_cast<double>(two.truth_samples), 6400.0, 4.0);
  EXPECT_DOUBLE_EQ(one.completeness_pct, 100.0);
  EXPECT_NEAR(one.mean_distance_mm, 1.0, 1e-5);
  EXPECT_EQ(one.outliers, 0u);
  // Instance 2: samples within 2 mm of the covered half: (20 + 2) / 40 of its area.
  EXPECT_NEAR(two.completeness_pct, 55.0, 1.0);
  EXPECT_NEAR(two.mean_distance_mm, 0.5, 1e-5);
  EXPECT_EQ(two.outliers, 100u);
  // Inliers counted by hand: the 201 x 201 grid on instance 1, the 41 x 81 grid on instance 2.
  EXPECT_EQ(one.inliers, 201u * 201u);
  EXPECT_EQ(two.inliers, 41u * 81u);
  // The scene's counts are the instances' sums.
  EXPECT_EQ(one.truth_samples + two.truth_samples, r.truth_samples);
  EXPECT_EQ(one.truth_samples_reached + two.truth_samples_reached, r.truth_samples_reached);
  EXPECT_EQ(one.inliers + two.inliers, r.inliers);
  EXPECT_EQ(one.outliers + two.outliers, r.outliers);
  const double pooled = (one.mean_distance_mm * static_cast<double>(one.inliers) +
                         two.mean_distance_mm * static_cast<double>(two.inliers)) /
                        static_cast<double>(r.inliers);
  EXPECT_NEAR(pooled, r.mean_distance_mm, 1e-9);
}

TEST(SurfaceMetrics, AnInstanceWithoutVerticesHasZeroCompletenessAndNoMean) {
  const TruthSurface t = two_instance_truth();
  const SurfaceMetrics r = evaluate_surface(grid_mesh(-50, 50, 0.0f), t);
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[1].label, 2);
  EXPECT_EQ(r.instances[1].truth_samples_reached, 0u);
  EXPECT_DOUBLE_EQ(r.instances[1].completeness_pct, 0.0);
  EXPECT_TRUE(std::isnan(r.instances[1].mean_distance_mm));
  // A fusion without a surface: every instance with samples, none reached.
  const SurfaceMetrics e = empty_surface_metrics(t);
  ASSERT_EQ(e.instances.size(), 2u);
  EXPECT_EQ(e.instances[0].truth_samples, r.instances[0].truth_samples);
  EXPECT_EQ(e.instances[1].truth_samples_reached, 0u);
}

TEST(SurfaceMetrics, InstanceLabelsNeedNotBeConsecutiveOrSmall) {
  // Labels 1 and 1000000 (a number from a file, Object_<k>): two instances, nothing in between.
  const TruthSurface t = two_instance_truth(1000000);
  Mesh m = grid_mesh(-50, 50, 0.0f);
  for (float x = 180.0f; x <= 220.0f + 1e-4f; x += 0.5f) m.vertices.emplace_back(x, 0.0f, 0.0f);
  const SurfaceMetrics r = evaluate_surface(m, t);
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[0].label, 1);
  EXPECT_EQ(r.instances[1].label, 1000000);
  EXPECT_EQ(r.instances[1].inliers, 81u);
  EXPECT_DOUBLE_EQ(r.instances[0].completeness_pct, 100.0);
  // A strip 40 mm long: samples within 2 mm of the line y = 0, 4 / 40 of the square.
  EXPECT_NEAR(r.instances[1].completeness_pct, 10.0, 1.0);
}

TEST(SurfaceMetrics, PerInstanceJsonRoundTrips) {
  const TruthSurface t = two_instance_truth();
  const SurfaceMetrics r = evaluate_surface(grid_mesh(-50, 50, 0.0f), t);
  const nlohmann::json j = r.to_json();
  ASSERT_EQ(j["instances"].size(), 2u);
  EXPECT_EQ(j["instances"][1]["object"], "Object_2");
  EXPECT_TRUE(j["instances"][1]["mean_distance_mm"].is_null());
  const SurfaceMetrics back = SurfaceMetrics::from_json(j);
  ASSERT_EQ(back.instances.size(), 2u);
  EXPECT_EQ(back.instances[0].truth_samples, r.instances[0].truth_samples);
  EXPECT_DOUBLE_EQ(back.instances[0].mean_distance_mm, r.instances[0].mean_distance_mm);
  EXPECT_TRUE(std::isnan(back.instances[1].mean_distance_mm));
  // Results written before the per-instance numbers read back without them.
  nlohmann::json old = j;
  old.erase("instances");
  EXPECT_TRUE(SurfaceMetrics::from_json(old).instances.empty());
  nlohmann::json broken = j;
  broken["instances"][0].erase("inliers");
  EXPECT_THROW(SurfaceMetrics::from_json(broken), Error);
}

}  // namespace
}  // namespace binfuse::eval
