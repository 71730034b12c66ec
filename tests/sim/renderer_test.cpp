#include "binfuse/sim/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {
namespace {

// Camera at height h above the bin floor looking straight down (x right = world x, y down = -y).
Pose looking_down(double x, double y, double h) {
  Pose p = Pose::Identity();
  p.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  p.translation() = Eigen::Vector3d(x, y, h);
  return p;
}

SimScene scene_with_boxes(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& size,
                          const std::string& material = "matte") {
  SimScene s;
  s.parts.push_back(part_from_mesh("box", make_box(size), material_preset(material)));
  for (const auto& c : centres) {
    SceneObject o;
    o.T_world_object = Pose::Identity();
    o.T_world_object.translation() = c;
    s.objects.push_back(o);
  }
  return s;
}

TEST(Renderer, ExactDepthOfTheFloorEqualsTheAnalyticPlane) {
  const SimScene scene;  // empty bin
  const RayScene rays(scene);
  const Camera cam = StereoRig::ensenso_default().scaled(0.25).left;
  // Tilted camera: depth of the plane z = 0 from ray-plane intersection, computed independently.
  const Pose pose = look_at({60, -200, 400}, {10, 0, 0}, Eigen::Vector3d::UnitZ());
  DepthImage depth;
  LabelImage labels;
  render_truth(rays, cam, pose, depth, labels);
  int checked = 0;
  for (int v = 0; v < cam.height; v += 3)
    for (int u = 0; u < cam.width; u += 3) {
      const Eigen::Vector3d d = pose.linear() * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
      const double t = -pose.translation().z() / d.z();
      const Eigen::Vector3d p = pose.translation() + t * d;
      // Well inside the floor and not hidden by a wall (walls are 90 mm high): check the depth.
      if (std::abs(p.x()) > 100 || std::abs(p.y()) > 40) continue;
      EXPECT_NEAR(depth(v, u), t, 1e-3 * t) << u << "," << v;
      EXPECT_EQ(labels(v, u), 0);
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

TEST(Renderer, BoxTopDepthAreaAndRigFormula) {
  // A 40 x 30 x 20 mm box on the floor seen from 420 mm straight above.
  const SimScene scene = scene_with_boxes({{20, 10, 10}}, {40, 30, 20});
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const Pose left = looking_down(0, 0, 420);
  DepthImage depth, depth_r;
  LabelImage labels, labels_r;
  render_truth(rays, rig.left, left, depth, labels);
  render_truth(rays, rig.right, right_camera_pose(rig, left), depth_r, labels_r);
  double n = 0, sum_u = 0, n_r = 0, sum_u_r = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      if (labels(v, u) == 1) {
        EXPECT_NEAR(depth(v, u), 400.0, 1e-3);  // top face at z = 20 (the sides are not visible)
        n += 1, sum_u += u;
      }
      // The right camera also sees the box's +x side; count the top face (depth 400) only.
      if (labels_r(v, u) == 1 && std::abs(depth_r(v, u) - 400.0) < 1e-3) n_r += 1, sum_u_r += u;
    }
  // Projected area of the top face: 40 x 30 mm at 400 mm.
  const double expected_px = 40 * 30 * (rig.left.fx / 400.0) * (rig.left.fy / 400.0);
  EXPECT_NEAR(n, expected_px, 0.05 * expected_px);
  EXPECT_NEAR(n_r, expected_px, 0.05 * expected_px);
  // SPEC §2.1: x_r = x_l - f B / Z + (cx_r - cx_l); here the shift is negative.
  const double shift = rig.shift_from_depth(400.0);
  EXPECT_LT(shift, 0.0);
  // Centroids of pixel sets are quantised by the sampling grid: up to half a pixel.
  EXPECT_NEAR(sum_u / n - sum_u_r / n_r, shift, 0.5);
  // A single point: projection into the right camera equals the rig formula.
  const Eigen::Vector3d x_world(25, 12, 20);
  const Eigen::Vector3d pl = left.inverse() * x_world;
  const Eigen::Vector3d pr = right_camera_pose(rig, left).inverse() * x_world;
  EXPECT_NEAR(rig.right.project(pr).x(), rig.right_column(rig.left.project(pl).x(), pl.z()), 1e-9);
  EXPECT_NEAR(rig.right.project(pr).y(), rig.left.project(pl).y(), 1e-9);
}

TEST(Renderer, RightVisibleMaskMarksTheFloorHiddenBehindABox) {
  // A 30 mm tall box at the origin; the right camera (101 mm to +x) cannot see the floor just
  // to the -x side of the box. Height 30 at 420 mm: the hidden strip is 30 x 101 / 390 = 7.8 mm.
  const SimScene scene = scene_with_boxes({{0, 0, 15}}, {40, 40, 30});
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const Pose left = looking_down(-50, 0, 420);
  DepthImage dl, dr;
  LabelImage ll, lr;
  render_truth(rays, rig.left, left, dl, ll);
  render_truth(rays, rig.right, right_camera_pose(rig, left), dr, lr);
  const auto mask = right_visible_mask(rig, dl, dr);
  int hidden = 0;
  for (int v = 0; v < dl.rows; ++v)
    for (int u = 0; u < dl.cols; ++u) {
      if (ll(v, u) != 0 || mask(v, u) != 0) continue;
      const Eigen::Vector3d p = left * rig.left.backproject(u, v, dl(v, u));
      if (std::abs(p.z()) > 0.01 || std::abs(p.y()) > 15 || std::abs(p.x()) > 60) continue;
      ++hidden;
      EXPECT_LT(p.x(), -20.0 + 0.5);   // behind the box's -x face ...
      EXPECT_GT(p.x(), -20.0 - 9.0);   // ... within the shadow strip
    }
  EXPECT_GT(hidden, 10);
}

TEST(Renderer, VisibilityMatchesMasksAndUnoccludedRenders) {
  // Box 2 lies on box 1 and hides part of it from the camera.
  const SimScene both = scene_with_boxes({{0, 0, 10}, {25, 0, 30}}, {60, 30, 20});
  const RayScene rays(both);
  const Camera cam = StereoRig::ensenso_default().scaled(0.25).left;
  const Pose pose = looking_down(0, 0, 450);
  DepthImage depth;
  LabelImage labels;
  render_truth(rays, cam, pose, depth, labels);
  const Visibility vis = compute_visibility(rays, cam, pose, labels);
  // Independent truth for the projected area: box 1 rendered alone.
  const SimScene alone = scene_with_boxes({{0, 0, 10}}, {60, 30, 20});
  DepthImage d1;
  LabelImage l1;
  render_truth(RayScene(alone), cam, pose, d1, l1);
  EXPECT_EQ(vis.projected_px[1], cv::countNonZero(l1 == 1));
  EXPECT_EQ(vis.visible_px[1], cv::countNonZero(labels == 1));
  EXPECT_EQ(vis.visible_px[2], cv::countNonZero(labels == 2));
  EXPECT_DOUBLE_EQ(vis.fraction(2), 1.0);
  EXPECT_GT(vis.fraction(1), 0.3);
  EXPECT_LT(vis.fraction(1), 0.7);
}

TEST(Renderer, ImagesAreDeterministicAndPhysicallyOrdered) {
  const SimScene scene = scene_with_boxes({{-50, 0, 10}, {50, 0, 10}}, {60, 60, 20});
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  const Pose pose = looking_down(0, 0, 450);
  const RenderConfig config;
  const ViewImages a = render_view(rays, rig, pose, config, 3);
  const ViewImages b = render_view(rays, rig, pose, config, 3);
  const ViewImages c = render_view(rays, rig, pose, config, 4);
  EXPECT_EQ(cv::norm(a.pattern_left, b.pattern_left, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(a.sprayed_right, b.sprayed_right, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(a.pattern_left, c.pattern_left, cv::NORM_L1), 0.0);  // other noise
  // Projector off: only room light, much darker than the projector's dots.
  EXPECT_LT(cv::mean(a.stereo_left)[0] / config.sensor.ambient_exposure_gain, 0.5 * cv::mean(a.pattern_left)[0]);
  // Matte white boxes (albedo 0.7) are brighter than the bin floor (0.45) and their dots reach
  // about albedo x exposure at 430 mm.
  const double box = cv::mean(a.pattern_left, a.labels == 1)[0];
  const double floor = cv::mean(a.pattern_left, a.labels == 0)[0];
  EXPECT_GT(box, floor);
  double peak = 0;
  cv::minMaxLoc(a.pattern_left, nullptr, &peak, nullptr, nullptr, a.labels == 1);
  EXPECT_GT(peak, 0.5 * 0.7 * config.sensor.exposure_dn);
}

TEST(Renderer, LightFallsOffWithDistanceSquared) {
  const SimScene scene;
  const RayScene rays(scene);
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  RenderConfig config;
  config.sensor.read_noise_dn = 0.0;
  config.projector.ambient = 0.0;
  // The same floor patch from 300 and 600 mm: mean grey value ratio 4 (1/r^2, normal incidence),
  // measured on the pixels that see the central floor patch.
  double mean[2];
  int k = 0;
  for (double h : {300.0, 600.0}) {
    const ViewImages v = render_view(rays, rig, looking_down(0, 0, h), config, 1);
    cv::Mat_<uint8_t> mask(v.labels.size(), uint8_t{0});
    const Camera& c = rig.left;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x) {
        const double wx = (x - c.cx) / c.fx * h, wy = (y - c.cy) / c.fy * h;
        if (std::abs(wx) < 40 && std::abs(wy) < 40) mask(y, x) = 255;
      }
    mean[k++] = cv::mean(v.pattern_left, mask)[0];
  }
  EXPECT_NEAR(mean[0] / mean[1], 4.0, 0.6);
}

TEST(Renderer, MirrorPartsShowHolesAndSaturateWhereMatteDoNot) {
  // Chrome vs matte box: chrome's diffuse part is tiny, so most of its pixels are dark. Seen from
  // straight above, the projector's highlight (half vector along the normal) saturates.
  const StereoRig rig = StereoRig::ensenso_default().scaled(0.25);
  // Inclined 30 degrees, so the projector's mirror highlight of the flat top misses the camera.
  const Pose pose = look_at({0, -225, 390}, {0, 0, 20}, Eigen::Vector3d::UnitY());
  const RenderConfig config;
  const SimScene chrome = scene_with_boxes({{0, 0, 10}}, {80, 80, 20}, "chrome");
  const SimScene matte = scene_with_boxes({{0, 0, 10}}, {80, 80, 20}, "matte");
  const ViewImages c = render_view(RayScene(chrome), rig, pose, config, 1);
  const ViewImages m = render_view(RayScene(matte), rig, pose, config, 1);
  const double mean_c = cv::mean(c.pattern_left, c.labels == 1)[0];
  const double mean_m = cv::mean(m.pattern_left, m.labels == 1)[0];
  EXPECT_LT(mean_c, 0.5 * mean_m);
  const ViewImages top = render_view(RayScene(chrome), rig, looking_down(0, 0, 450), config, 1);
  EXPECT_GT(cv::countNonZero(top.pattern_left == 255), 20);
  EXPECT_EQ(cv::countNonZero(m.pattern_left == 255), 0);
  // Sprayed: the chrome box renders as the matte coating.
  EXPECT_GT(cv::mean(c.sprayed_left, c.labels == 1)[0], mean_c);
}

}  // namespace
}  // namespace binfuse::sim
