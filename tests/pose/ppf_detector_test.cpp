// The PPF detector on a model placed at known poses: noise-free, noisy, with clutter of other
// instances; determinism across thread counts; bad input.
#include "binfuse/pose/ppf_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/pose/pose_error.h"
#include "pose_test_scene.h"

namespace binfuse::pose {
namespace {

using test::make_test_pose;

struct Fixture {
  Mesh mesh = test::make_test_part();  // asymmetric: ADD applies
  PpfModel model = train_ppf_model(mesh);
  PoseErrorMetric metric{sample_mesh_surface(mesh, 1.0).points};
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

PpfConfig config_for(const test::TestSceneConfig& sc) {
  PpfConfig c;
  c.viewpoint = sc.camera;
  return c;
}

void expect_found(const PpfDetection& det, const Pose& truth, double refined_ratio) {
  const Fixture& f = fixture();
  ASSERT_FALSE(det.hypotheses.empty());
  const PoseHypothesis& top = det.hypotheses.front();
  const double d = f.model.diameter_mm;
  const double before = f.metric.add(top.T_unrefined, truth);
  const double after = f.metric.add(top.T_scene_model, truth);
  EXPECT_LT(before, 0.1 * d) << "top hypothesis before ICP";
  EXPECT_LT(after, refined_ratio * d) << "after ICP (before: " << before << " mm)";
  EXPECT_LT(after, before) << "ICP should move closer";
  EXPECT_TRUE(top.refined);
  EXPECT_GT(top.icp.inlier_fraction, 0.1);
}

TEST(PpfDetector, ModelAtAKnownPoseNoiseFree) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  const Pose truth = make_test_pose(0.9, {0.3, -0.5, 0.8}, {10, -5, 20});
  const PpfDetection det = detect(fixture().model, test::make_test_scene(fixture().mesh, {truth}, sc),
                                  config_for(sc));
  expect_found(det, truth, 0.02);
  EXPECT_GT(det.stats.normals_estimated, 0u);
  EXPECT_GT(det.stats.pairs, 0u);
}

TEST(PpfDetector, ModelAtAKnownPoseNoisy) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  sc.noise_mm = 0.5;
  const Pose truth = make_test_pose(2.1, {-0.2, 0.9, 0.4}, {-15, 8, 25});
  const PpfDetection det = detect(fixture().model, test::make_test_scene(fixture().mesh, {truth}, sc),
                                  config_for(sc));
  expect_found(det, truth, 0.03);
}

TEST(PpfDetector, WithClutterOfOtherInstances) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 70.0;
  sc.noise_mm = 0.3;
  const std::vector<Pose> truths = {make_test_pose(0.4, {1, 0.2, 0}, {-35, -25, 20}),
                                    make_test_pose(2.5, {0.1, 0.3, 1}, {30, -20, 18}),
                                    make_test_pose(1.3, {-0.6, 1, 0.2}, {0, 35, 22})};
  const PpfDetection det = detect(fixture().model, test::make_test_scene(fixture().mesh, truths, sc),
                                  config_for(sc));
  ASSERT_FALSE(det.hypotheses.empty());
  const double d = fixture().model.diameter_mm;
  auto best_error = [&](const Pose& T) {
    double best = 1e30;
    for (const Pose& t : truths) best = std::min(best, fixture().metric.add(T, t));
    return best;
  };
  EXPECT_LT(best_error(det.hypotheses.front().T_unrefined), 0.1 * d);
  EXPECT_LT(best_error(det.hypotheses.front().T_scene_model), 0.03 * d);
  // The top 5 refined hypotheses find at least two of the three instances.
  int found = 0;
  for (const Pose& t : truths) {
    for (size_t k = 0; k < std::min<size_t>(5, det.hypotheses.size()); ++k)
      if (fixture().metric.add(det.hypotheses[k].T_scene_model, t) < 0.1 * d) {
        ++found;
        break;
      }
  }
  EXPECT_GE(found, 2);
}

TEST(PpfDetector, SuppressionKeepsCentresApart) {
  // Every two hypotheses' model centres are at least suppression_ratio d apart; without the
  // suppression the same instance comes back several times.
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  const PointCloud scene =
      test::make_test_scene(fixture().mesh, {make_test_pose(1.9, {0.4, 0.1, 1}, {0, 5, 20})}, sc);
  PpfConfig c = config_for(sc);
  c.refine_icp = false;
  const double d = fixture().model.diameter_mm;
  auto min_distance = [&](const PpfDetection& det) {
    double best = 1e30;
    for (size_t i = 0; i < det.hypotheses.size(); ++i)
      for (size_t j = i + 1; j < det.hypotheses.size(); ++j) {
        const Eigen::Vector3d ci = det.hypotheses[i].T_scene_model * fixture().model.centroid.cast<double>();
        const Eigen::Vector3d cj = det.hypotheses[j].T_scene_model * fixture().model.centroid.cast<double>();
        best = std::min(best, (ci - cj).norm());
      }
    return best;
  };
  const PpfDetection with = detect(fixture().model, scene, c);
  ASSERT_GE(with.hypotheses.size(), 2u);
  EXPECT_GE(min_distance(with), 0.1 * d);
  c.suppression_ratio = 0.0;
  const PpfDetection without = detect(fixture().model, scene, c);
  EXPECT_LT(min_distance(without), 0.1 * d);
}

TEST(PpfDetector, IdenticalForAnyThreadCount) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  sc.noise_mm = 0.3;
  const PointCloud scene =
      test::make_test_scene(fixture().mesh, {make_test_pose(1.0, {0, 1, 1}, {0, 0, 20})}, sc);
  PpfDetection one, two;
  {
    ThreadLimit limit(1);
    one = detect(fixture().model, scene, config_for(sc));
  }
  {
    ThreadLimit limit(2);
    two = detect(fixture().model, scene, config_for(sc));
  }
  ASSERT_EQ(one.hypotheses.size(), two.hypotheses.size());
  for (size_t k = 0; k < one.hypotheses.size(); ++k) {
    EXPECT_EQ(one.hypotheses[k].score, two.hypotheses[k].score);
    EXPECT_EQ(one.hypotheses[k].T_scene_model.matrix(), two.hypotheses[k].T_scene_model.matrix());
  }
}

// The largest accumulator cell over all reference points, voted the plain way: each vote into its
// alpha bin and, within the spread of a border, into the neighbouring bin as well (a second
// increment), in double precision. The detector counts each vote once in a sub-cell and sums
// the sub-cells afterwards; both must give the same cells.
double brute_force_best_votes(const PpfModel& model, const PointCloud& scene, const PpfConfig& c) {
  const int A = model.quantisation.angle_bins;
  const double step = 2.0 * std::numbers::pi / A;
  double best = 0.0;
  for (size_t r = 0; r < scene.size(); r += static_cast<size_t>(c.reference_point_step)) {
    std::map<std::pair<uint32_t, int>, int> cells;
    const Eigen::Isometry3f Ts = canonical_transform(scene.points[r], scene.normals[r]);
    for (size_t j = 0; j < scene.size(); ++j) {
      if (j == r) continue;
      QuantisedFeature qf;
      if (!quantise(compute_ppf(scene.points[r], scene.normals[r], scene.points[j], scene.normals[j]),
                    model.quantisation, qf))
        continue;
      const double alpha_s = planar_angle(Ts, scene.points[j]);
      uint32_t keys[16];
      const int nk = neighbour_keys(qf, model.quantisation, c.feature_spread_fraction, keys);
      for (int k = 0; k < nk; ++k)
        for (const PpfEntry& e : model.bucket(keys[k])) {
          double x = (e.alpha - alpha_s + std::numbers::pi) / step;
          x -= A * std::floor(x / A);
          const int b = std::min(static_cast<int>(x), A - 1);
          const double frac = x - b;
          ++cells[{e.model_point, b}];
          if (frac < c.alpha_spread_fraction) ++cells[{e.model_point, (b + A - 1) % A}];
          else if (frac >= 1.0 - c.alpha_spread_fraction) ++cells[{e.model_point, (b + 1) % A}];
        }
    }
    for (const auto& [cell, votes] : cells) best = std::max(best, static_cast<double>(votes));
  }
  return best;
}

TEST(PpfDetector, SubCellVotingEqualsVotingTwice) {
  test::TestSceneConfig sc;
  sc.spacing_mm = 1.5;
  const PointCloud scene = test::make_test_scene(fixture().mesh, {make_test_pose(0.7, {1, 2, 3}, {5, -3, 20})}, sc);
  for (const float spread : {0.5f, 0.25f, 0.0f}) {  // 2, 3 and 3 sub-cells per bin
    PpfConfig c = config_for(sc);
    c.alpha_spread_fraction = spread;
    c.suppression_ratio = 0.0;  // every cluster kept: the best single pose is some hypothesis's
    c.max_hypotheses = 100000;
    c.refine_icp = false;
    const PpfDetection det = detect(fixture().model, scene, c);
    float best = 0.0f;
    for (const auto& h : det.hypotheses) best = std::max(best, h.votes);
    const double expected = brute_force_best_votes(fixture().model, det.scene, c);
    ASSERT_GT(expected, 10.0);
    // Double against single precision: a vote within rounding of a bin border may fall on the
    // other side; a handful of such votes at most.
    EXPECT_NEAR(best, expected, 0.01 * expected) << "spread " << spread;
  }
}

// The voting's alpha spreading (one increment per vote in a sub-cell of its bin, branch-free
// selects): off, within a quarter bin of a border, and always the nearer bin all find the part;
// spreading only adds votes to accumulator cells, and here the best single pose gains with it.
TEST(PpfDetector, AlphaSpreadingOffPartialAndFull) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  const Pose truth = make_test_pose(2.6, {-0.4, 0.2, 0.9}, {-8, 6, 22});  // alpha differences wrap
  const PointCloud scene = test::make_test_scene(fixture().mesh, {truth}, sc);
  float previous_votes = 0.0f;
  for (const float spread : {0.0f, 0.25f, 0.5f}) {
    PpfConfig c = config_for(sc);
    c.alpha_spread_fraction = spread;
    const PpfDetection det = detect(fixture().model, scene, c);
    SCOPED_TRACE(spread);
    expect_found(det, truth, 0.02);
    float best = 0.0f;
    for (const auto& h : det.hypotheses) best = std::max(best, h.votes);
    EXPECT_GE(best, previous_votes);
    previous_votes = best;
  }
}

TEST(PpfDetector, ProvidedNormalsAreUsedAndCropBoxApplies) {
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  sc.with_normals = true;
  const Pose truth = make_test_pose(0.5, {1, 1, 0}, {0, 0, 25});
  PointCloud scene = test::make_test_scene(fixture().mesh, {truth}, sc);
  PpfConfig c = config_for(sc);
  c.crop_box = Eigen::AlignedBox3f(Eigen::Vector3f(-60, -60, 1), Eigen::Vector3f(60, 60, 100));  // floor cut
  const PpfDetection det = detect(fixture().model, scene, c);
  EXPECT_LT(det.stats.cropped_points, det.stats.input_points);
  EXPECT_EQ(det.stats.normals_estimated, 0u);  // the cloud's own normals were used
  EXPECT_LT(fixture().metric.add(det.hypotheses.at(0).T_scene_model, truth), 0.02 * fixture().model.diameter_mm);
  c.crop_box = Eigen::AlignedBox3f(Eigen::Vector3f(500, 500, 500), Eigen::Vector3f(600, 600, 600));
  EXPECT_THROW(detect(fixture().model, scene, c), Error);
}

TEST(PpfDetector, ModelCloudWithoutNormals) {
  // The model given as a bare cloud: PCA normals, oriented away from the centroid.
  PointCloud bare;
  bare.points = sample_mesh_surface(fixture().mesh, 1.0).points;
  const PpfModel model = train_ppf_model(bare);
  EXPECT_NEAR(model.diameter_mm, fixture().model.diameter_mm, 0.02 * fixture().model.diameter_mm);
  test::TestSceneConfig sc;
  sc.floor_half_size_mm = 35.0;
  const Pose truth = make_test_pose(0.7, {0.5, -1, 0.3}, {5, 5, 25});
  const PpfDetection det = detect(model, test::make_test_scene(fixture().mesh, {truth}, sc), config_for(sc));
  ASSERT_FALSE(det.hypotheses.empty());
  EXPECT_LT(fixture().metric.add(det.hypotheses.front().T_scene_model, truth), 0.1 * model.diameter_mm);
}

TEST(PpfDetector, BadInput) {
  PpfConfig c;
  EXPECT_THROW(detect(fixture().model, PointCloud{}, c), Error);  // empty scene
  PointCloud tiny;  // a scene far smaller than the model (metres vs mm)
  for (int i = 0; i < 100; ++i) tiny.points.emplace_back(0.001f * static_cast<float>(i % 10), 0.001f * static_cast<float>(i / 10), 0.0f);
  try {
    detect(fixture().model, tiny, c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("far smaller"), std::string::npos) << e.what();
  }
  c.max_hypotheses = 0;  // K = 0
  EXPECT_THROW(c.validate("test"), Error);
  c = PpfConfig{};
  c.peak_ratio = 1.5;
  EXPECT_THROW(c.validate("test"), Error);
}

}  // namespace
}  // namespace binfuse::pose
