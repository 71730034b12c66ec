// The line-of-sight test of one eye (eval/sensor_visibility): occlusion segments against a mesh,
// and the cheap tests before them (behind the eye, outside the image, the unmeasured side).
#include "binfuse/eval/sensor_visibility.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::eval {
namespace {

// A 20 x 20 mm square in the plane z = 10, centred on the z axis.
Mesh square_at_10mm() {
  Mesh m;
  m.vertices = {{-10, -10, 10}, {10, -10, 10}, {10, 10, 10}, {-10, 10, 10}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(OcclusionScene, ASegmentIsBlockedOnlyWhenItCrossesTheMesh) {
  const OcclusionScene scene(square_at_10mm());
  const std::vector<Eigen::Vector3f> from = {{0, 0, 0}, {0, 0, 0}, {30, 0, 0}, {0, 0, 11}};
  const std::vector<Eigen::Vector3f> to = {{0, 0, 20}, {0, 0, 9.9f}, {30, 0, 20}, {5, 5, 40}};
  std::vector<uint8_t> is_free(from.size(), 7);
  scene.segments_free(from.data(), to.data(), from.size(), is_free.data());
  EXPECT_EQ(is_free[0], 0) << "crosses the square";
  EXPECT_EQ(is_free[1], 1) << "ends before the square";
  EXPECT_EQ(is_free[2], 1) << "passes beside it";
  EXPECT_EQ(is_free[3], 1) << "starts above it";
}

TEST(OcclusionScene, ManySegmentsInBatchesGiveTheSameAnswersAsOneByOne) {
  const OcclusionScene scene(square_at_10mm());
  std::vector<Eigen::Vector3f> from, to;
  for (int i = 0; i < 1000; ++i) {  // more than one batch of 256
    from.emplace_back(static_cast<float>(i % 40 - 20) + 0.5f, 0.0f, 0.0f);  // never on the square's edge
    to.emplace_back(0.0f, static_cast<float>(i % 7), 30.0f);
  }
  std::vector<uint8_t> all(from.size());
  scene.segments_free(from.data(), to.data(), from.size(), all.data());
  for (size_t i = 0; i < from.size(); ++i) {
    uint8_t one = 0;
    scene.segments_free(&from[i], &to[i], 1, &one);
    ASSERT_EQ(one, all[i]) << i;
    // Independent truth: where the segment meets z = 10 (a third of the way up).
    const Eigen::Vector3f q = from[i] + (to[i] - from[i]) * (10.0f / 30.0f);
    const bool crosses = std::abs(q.x()) < 10.0f && std::abs(q.y()) < 10.0f;
    EXPECT_EQ(all[i], crosses ? 0 : 1) << i;
  }
}

TEST(KeepSeenByEye, FrontImageSideAndOcclusionAreAllRequired) {
  Mesh occluder = square_at_10mm();
  for (auto& v : occluder.vertices) v += Eigen::Vector3f(95, 0, 0);  // over x in [85, 105]: out of the way of most points
  const OcclusionScene scene(occluder);
  // A camera 100 mm above the origin looking down (camera z = -world z).
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 100);
  T.linear() = Eigen::Matrix3d(Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
  const Camera cam{100.0, 100.0, 50.0, 50.0, 100, 100, 1.0};  // sees |x|, |y| < 50 mm at z = 0
  const Eigen::Vector3d reference(0, 0, 100);
  const std::vector<Eigen::Vector3f> points = {
      {0, 0, 0},      // in view, facing up: seen
      {0, 0, 0},      // the same with its normal pointing down: turned to the reference, seen
      {80, 0, 0},     // outside the image
      {0, 0, 200},    // behind the camera
      {100, 0, 0},    // under the occluder (and outside the image: use the projector below)
      {0, 0, 0},      // side wall facing +x, camera above: grazing, the eye on the surface plane
      {0, 0, 0},      // excluded beforehand: keep = 0 stays 0
  };
  const std::vector<Eigen::Vector3f> normals = {{0, 0, 1}, {0, 0, -1}, {0, 0, 1}, {0, 0, 1},
                                                {0, 0, 1}, {1, 0, 0},  {0, 0, 1}};
  std::vector<uint8_t> keep = {1, 1, 1, 1, 1, 1, 0};
  keep_seen_by_eye(scene, points, normals, reference, Eye{T, &cam}, LineOfSightConfig{}, keep);
  EXPECT_EQ(keep, (std::vector<uint8_t>{1, 1, 0, 0, 0, 0, 0}));

  // A projector (no image bounds) at the same place: the point under the occluder is in front of
  // it but shadowed, the far point outside the camera image is lit.
  std::vector<uint8_t> lit = {1, 1, 1, 1, 1, 1, 0};
  keep_seen_by_eye(scene, points, normals, reference, Eye{T, nullptr}, LineOfSightConfig{}, lit);
  EXPECT_EQ(lit, (std::vector<uint8_t>{1, 1, 1, 0, 0, 0, 0}));

  std::vector<uint8_t> wrong_size(2, 1);
  EXPECT_THROW(keep_seen_by_eye(scene, points, normals, reference, Eye{T, &cam}, LineOfSightConfig{}, wrong_size),
               Error);
}

TEST(KeepSeenByEye, TheMeasuredSideIsTheOneFacingTheReference) {
  const OcclusionScene scene(Mesh{});
  Pose T = Pose::Identity();  // an eye at the origin looking along +z
  const std::vector<Eigen::Vector3f> points = {{0, 0, 50}};
  const std::vector<Eigen::Vector3f> normals = {{0, 0, 1}};
  // The reference (left camera) beyond the surface: the measured side faces +z, away from the eye.
  std::vector<uint8_t> keep = {1};
  keep_seen_by_eye(scene, points, normals, Eigen::Vector3d(0, 0, 100), Eye{T, nullptr}, LineOfSightConfig{}, keep);
  EXPECT_EQ(keep[0], 0);
  keep = {1};
  keep_seen_by_eye(scene, points, normals, Eigen::Vector3d(0, 0, -10), Eye{T, nullptr}, LineOfSightConfig{}, keep);
  EXPECT_EQ(keep[0], 1);
}

}  // namespace
}  // namespace binfuse::eval
