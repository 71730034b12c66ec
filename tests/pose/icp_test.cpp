// Point-to-plane ICP: a perturbed pose of a model converges back to the truth.
#include "binfuse/pose/icp.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/pose/pose_error.h"
#include "binfuse/pose/sampling.h"
#include "binfuse/sim/parts.h"
#include "pose_test_scene.h"

namespace binfuse::pose {
namespace {

TEST(Icp, ConvergesFromAPerturbedPose) {
  const sim::PartModel part = sim::make_part("DIN_connector");
  const PointCloud model = sample_mesh_surface(part.mesh, 0.5);  // dense samples, exact normals
  const geometry::KdTree model_tree(model.points);
  const Pose truth = test::make_test_pose(0.8, {0.2, 1, 0.3}, {5, 10, 30});
  // Scene: the surface facing a camera above under the true pose (independent samples), plus
  // a floor of clutter that ICP must reject.
  test::TestSceneConfig sc;
  sc.spacing_mm = 1.3;
  sc.floor_half_size_mm = 30.0;
  const PointCloud scene = test::make_test_scene(part.mesh, {truth}, sc);
  const Pose start = truth * test::make_test_pose(0.06, {1, -1, 0.5}, {1.5, -1.0, 0.8});
  IcpConfig c;
  c.max_correspondence_mm = 4.4;
  c.min_correspondence_mm = 0.9;
  const IcpResult r = refine_point_to_plane(scene.points, model_tree, model.normals, start, c);
  const PoseErrorMetric metric(part.mesh.vertices);
  EXPECT_GT(metric.add(start, truth), 2.0);
  EXPECT_LT(metric.add(r.T_scene_model, truth), 0.05);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.inlier_fraction, 0.2);
  EXPECT_LT(r.rmse_mm, 0.1);
}

TEST(Icp, BadInput) {
  const std::vector<Eigen::Vector3f> pts = {{0, 0, 0}, {1, 0, 0}};
  const geometry::KdTree tree(pts);
  const std::vector<Eigen::Vector3f> one_normal = {{0, 0, 1}};
  EXPECT_THROW(refine_point_to_plane(pts, tree, one_normal, Pose::Identity()), Error);
  IcpConfig c;
  c.max_iterations = 0;
  EXPECT_THROW(c.validate("icp"), Error);
  c = IcpConfig{};
  c.min_correspondence_mm = 10.0;  // > max
  EXPECT_THROW(c.validate("icp"), Error);
}

}  // namespace
}  // namespace binfuse::pose
