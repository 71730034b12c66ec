// The view-utility model and the greedy planner on constructed scenes (issue 15's tests): an
// unobserved box side is preferred to an already converged floor; a view into the specular lobe of
// a mirror-like plane scores lower than an oblique one; the planner takes the best candidate each
// step and refuses bad input.
#include "binfuse/nbv/view_utility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/nbv/planner.h"

namespace binfuse::nbv {
namespace {

constexpr double kBaselineMm = 20.0;

Camera narrow_camera() {
  Camera c;
  c.fx = c.fy = 400.0;
  c.width = 160;
  c.height = 128;
  c.cx = 79.5;
  c.cy = 63.5;
  return c;
}

fusion::GridConfig grid_config() {
  fusion::GridConfig g;
  g.voxel_size_mm = 1.0;
  g.block_size = 8;  // 8 mm cells
  return g;
}

// A floor (z = 0) with a 40 mm box standing on it at the origin.
AnalyticScene floor_and_box() {
  AnalyticScene s;
  s.add_plane({0, 0, 0}, {0, 0, 1});
  Pose box = Pose::Identity();
  box.translation() = Eigen::Vector3d(0, 0, 20);
  s.add_box(box, {20, 20, 20}, 1);
  return s;
}

// A depth view of an analytic scene as an observation with constant sigma and pi.
fusion::Observation analytic_view(const AnalyticScene& scene, const Camera& camera, const Pose& T, double sigma_mm,
                                  double pi, const std::string& name = "view") {
  fusion::Observation o;
  o.name = name;
  o.camera = camera;
  o.T_world_camera = T;
  o.depth_mm = scene.render_depth(camera, T);
  o.sigma_mm = FloatImage(camera.height, camera.width, static_cast<float>(sigma_mm));
  o.inlier_probability = FloatImage(camera.height, camera.width, static_cast<float>(pi));
  return o;
}

struct Volume {
  fusion::SparseGrid<fusion::PsdfVoxel> grid{grid_config()};
  fusion::PsdfConfig psdf = [] {
    fusion::PsdfConfig p;
    p.truncation_mm = 3.0;
    return p;
  }();
  fusion::IntegrationConfig integration = [] {
    fusion::IntegrationConfig i;
    i.truncation_mm = 3.0;
    return i;
  }();
  void fuse(const fusion::Observation& o) {
    const fusion::PsdfPolicy policy(psdf, o.sigma_mm, o.inlier_probability);
    fusion::integrate(grid, o.depth_mm, o.camera, o.T_world_camera, integration, policy);
  }
};

const Eigen::AlignedBox3d kRoi(Eigen::Vector3d(-100, -100, -2), Eigen::Vector3d(100, 100, 80));

UtilityGrid make_utility_grid(const Volume& v, double pi0) {
  UtilityConfig c;
  c.ray_stride_px = 4;
  c.coverage_stride_px = 1;
  c.predicted_sigma_mm = 0.3;
  return UtilityGrid(kRoi, v.grid.config(), v.integration.truncation_mm, v.psdf.kappa, pi0, c);
}

// Fuses `times` views of the scene from T with a wide camera (it sees the whole ROI from 350-400 mm)
// and brings the utility grid up to date: carve, then refresh every block.
void observe(const AnalyticScene& scene, const Pose& T, double sigma_mm, double pi, int times, Volume& v, UtilityGrid& u) {
  Camera wide = narrow_camera();
  wide.fx = wide.fy = 60.0;
  const fusion::Observation o = analytic_view(scene, wide, T, sigma_mm, pi);
  for (int k = 0; k < times; ++k) v.fuse(o);
  u.carve(o.depth_mm, o.camera, T);
  u.refresh(v.grid);
}

TEST(UtilityGrid, CarvesFreeSpaceAndMarksConvergedSurfaces) {
  const AnalyticScene scene = floor_and_box();
  Volume v;
  UtilityGrid u = make_utility_grid(v, 0.9);
  const double empty = u.uncertainty_bits();
  EXPECT_NEAR(empty, u.unknown_block_gain() * u.dims().prod(), 1e-6 * empty);
  // The unknown block: every voxel of the band at the prior, 2 t / cell of the block.
  EXPECT_NEAR(u.unknown_block_gain(), u.unknown_voxel_gain() * 512 * (6.0 / 8.0), 1e-9);
  observe(scene, look_at({0, 0, 400}, {0, 0, 0}, {0, 1, 0}), 0.3, 0.9, 4, v, u);
  // Free air above the floor, converged floor and box top, unknown space behind the box's sides.
  const auto& air = u.cell(u.cell_of({60, 60, 40}));
  EXPECT_TRUE(air.flags & UtilityGrid::kSeenFree);
  EXPECT_FALSE(air.flags & UtilityGrid::kObserved);
  const auto& floor = u.cell(u.cell_of({60, 60, 0.5}));
  EXPECT_TRUE(floor.flags & UtilityGrid::kSurface);
  EXPECT_TRUE(floor.flags & UtilityGrid::kConverged);
  EXPECT_GT(std::abs(floor.normal.z()), 0.99f);
  const auto& top_face = u.cell(u.cell_of({0, 0, 39.5}));
  EXPECT_TRUE(top_face.flags & UtilityGrid::kConverged);
  // Inside the box: never seen, never observed.
  const auto& inside = u.cell(u.cell_of({0, 0, 20}));
  EXPECT_EQ(inside.flags, 0);
  EXPECT_LT(u.uncertainty_bits(), empty);
  // A converged voxel is worth less than one seen once, which is worth less than an unknown one.
  fusion::PsdfVoxel once{0.0f, 0.09f, 9.0f, 1.0f, 1}, often{0.0f, 0.09f / 4, 36.0f, 4.0f, 4};
  EXPECT_LT(u.voxel_gain(often), u.voxel_gain(once));
  EXPECT_LT(u.voxel_gain(once), u.unknown_voxel_gain());
}

TEST(ViewUtility, AnUnobservedBoxSideIsPreferredToAConvergedFloor) {
  const AnalyticScene scene = floor_and_box();
  Volume v;
  UtilityGrid u = make_utility_grid(v, 0.9);
  observe(scene, look_at({0, 0, 400}, {0, 0, 0}, {0, 1, 0}), 0.3, 0.9, 4, v, u);
  const MatchModel model;  // no angle preference: this test is about gain
  const Camera cam = narrow_camera();
  // Looking at the box's +x side (vertical: the top view never saw it) from 130 mm ...
  const SensorPose side = sensor_pose(look_at({150, 0, 20}, {0, 0, 20}, {0, 0, 1}), kBaselineMm);
  // ... and straight down at a patch of converged floor from the same distance.
  const SensorPose floor = sensor_pose(look_at({80, 80, 130}, {80, 80, 0}, {0, 1, 0}), kBaselineMm);
  const ViewUtility us = view_utility(u, model, cam, side), uf = view_utility(u, model, cam, floor);
  EXPECT_GT(us.rays_in_roi, 1000u);
  EXPECT_GT(uf.rays_in_roi, 1000u);
  EXPECT_GT(uf.rays_ending_on_surface, uf.rays_in_roi * 9 / 10);  // the floor stops them
  EXPECT_GT(us.utility_bits, 10.0 * uf.utility_bits);
}

TEST(ViewUtility, AViewIntoTheSpecularLobeScoresLowerThanAnObliqueOne) {
  // A plane observed once from a distance (unconverged), and a match model that has learned that
  // views within 30 degrees of the projector's mirror direction fail.
  AnalyticScene scene;
  scene.add_plane({0, 0, 0}, {0, 0, 1});
  Volume v;
  UtilityGrid u = make_utility_grid(v, 0.7);
  observe(scene, look_at({0, -150, 350}, {0, 0, 0}, {0, 1, 0}), 1.0, 0.6, 1, v, u);
  MatchModel model;
  for (int inc = 0; inc < 90; inc += 5)
    for (int spec = 0; spec < 180; spec += 5)
      for (int k = 0; k < 10; ++k) model.add({inc + 2.5, spec + 2.5}, spec >= 30);
  const Camera cam = narrow_camera();
  const SensorPose frontal = sensor_pose(look_at({0, 0, 200}, {0, 0, 0}, {0, 1, 0}), kBaselineMm);
  const double a = 40.0 * 3.14159265358979 / 180.0;
  const SensorPose oblique =
      sensor_pose(look_at({200 * std::sin(a), 0, 200 * std::cos(a)}, {0, 0, 0}, {0, 1, 0}), kBaselineMm);
  const ViewUtility uf = view_utility(u, model, cam, frontal), uo = view_utility(u, model, cam, oblique);
  EXPECT_GT(uf.rays_ending_on_surface, 1000u);
  EXPECT_GT(uo.rays_ending_on_surface, 1000u);
  EXPECT_LT(uf.mean_match, 0.5);
  EXPECT_GT(uo.mean_match, 0.9);
  EXPECT_LT(uf.utility_bits, 0.5 * uo.utility_bits);
  // Without the model the two views would score alike (the same plane, the same distance).
  EXPECT_NEAR(uf.unweighted_bits / uo.unweighted_bits, 1.0, 0.35);
}

TEST(ViewUtility, OccludedEndsGetNoWeight) {
  // A floor seen once; then the same candidate with its right camera and projector moved where the
  // floor hides every end of its rays from them.
  AnalyticScene scene;
  scene.add_plane({0, 0, 0}, {0, 0, 1});
  Volume v;
  UtilityGrid u = make_utility_grid(v, 0.9);
  observe(scene, look_at({0, 0, 400}, {0, 0, 0}, {0, 1, 0}), 1.0, 0.6, 1, v, u);
  const MatchModel model;
  SensorPose s = sensor_pose(look_at({0, 0, 150}, {0, 0, 0}, {0, 1, 0}), kBaselineMm);
  const ViewUtility open = view_utility(u, model, narrow_camera(), s);
  EXPECT_EQ(open.rays_occluded, 0u);
  // Put the projector and the right camera level with the floor, far to the sides: the floor's
  // surface cells lie between them and every end.
  s.projector_centre = Eigen::Vector3d(300, 0, 1);
  s.right_centre = Eigen::Vector3d(-300, 0, 1);
  const ViewUtility hidden = view_utility(u, model, narrow_camera(), s);
  EXPECT_EQ(hidden.rays_occluded, hidden.rays_ending_on_surface);
  EXPECT_DOUBLE_EQ(hidden.utility_bits, 0.0);
}

// Candidates on a ring around the box plus one that looks away from the region.
class AnalyticSource final : public ViewSource {
 public:
  AnalyticSource() : scene_(floor_and_box()), camera_(narrow_camera()) {
    camera_.fx = camera_.fy = 150.0;
    poses_.push_back(look_at({0, 0, 300}, {0, 0, 0}, {0, 1, 0}));
    for (int k = 0; k < 6; ++k) {
      const double a = k * 3.14159265358979 / 3.0;
      poses_.push_back(look_at({200 * std::cos(a), 200 * std::sin(a), 120}, {0, 0, 10}, {0, 0, 1}));
    }
    poses_.push_back(look_at({0, 0, 300}, {0, 0, 600}, {0, 1, 0}));  // looks up, away from the bin
  }
  size_t size() const override { return poses_.size(); }
  std::string name(size_t i) const override { return "view_" + std::to_string(i); }
  SensorPose sensor(size_t i) const override { return sensor_pose(poses_[i], kBaselineMm); }
  const Camera& camera() const override { return camera_; }
  fusion::Observation observe(size_t i) override {
    ++observed;
    return analytic_view(scene_, camera_, poses_[i], 0.3, 0.9, name(i));
  }
  std::optional<Eigen::AlignedBox3d> bin_box() const override { return kRoi; }
  std::vector<Pose> poses_;
  int observed = 0;

 private:
  AnalyticScene scene_;
  Camera camera_;
};

PlanConfig plan_config(size_t budget) {
  PlanConfig c;
  c.budget_views = budget;
  c.utility.ray_stride_px = 4;
  c.utility.coverage_stride_px = 2;
  c.utility.predicted_sigma_mm = 0.3;
  return c;
}

TEST(Planner, TakesTheBestCandidateEachStepAndReportsItsGain) {
  AnalyticSource source;
  Volume v;
  const MatchModel model;
  const Plan plan = plan_views(source, {v.grid, v.psdf, v.integration}, model, plan_config(4));
  ASSERT_EQ(plan.steps.size(), 4u);
  EXPECT_EQ(plan.steps[0].view, 0u);  // the start view
  EXPECT_EQ(source.observed, 4);      // only the chosen views are observed
  std::set<size_t> seen;
  double uncertainty = plan.initial_uncertainty_bits;
  for (const PlanStep& s : plan.steps) {
    EXPECT_TRUE(seen.insert(s.view).second) << "view taken twice";
    EXPECT_NE(s.view, 7u) << "the view that looks away was chosen";
    EXPECT_NEAR(s.realised_bits, uncertainty - s.uncertainty_bits, 1e-6 * uncertainty);
    EXPECT_GT(s.realised_bits, 0.0);
    // Once the air is carved, the prediction is the realised gain within a factor of 3 (the first
    // view's carving frees far more unknown air than its rays can collect, see docs/nbv.md).
    if (&s != &plan.steps.front()) {
      EXPECT_LT(s.predicted_bits, 3.0 * s.realised_bits);
      EXPECT_GT(s.predicted_bits, s.realised_bits / 3.0);
    }
    uncertainty = s.uncertainty_bits;
  }
  ASSERT_EQ(plan.warnings.size(), 1u);
  EXPECT_NE(plan.warnings[0].find("view_7"), std::string::npos);

  // Independently: after fusing the plan's first view, every other candidate's utility on a grid
  // built the same way; the planner's second view is their argmax.
  Volume w;
  UtilityGrid u(kRoi, w.grid.config(), w.integration.truncation_mm, w.psdf.kappa, model.overall_rate(),
                plan_config(4).utility);
  const fusion::Observation o = source.observe(0);
  w.fuse(o);
  u.carve(o.depth_mm, o.camera, o.T_world_camera, o.sigma_mm);
  u.refresh(w.grid);
  size_t best = 1;
  double best_bits = -1.0;
  for (size_t i = 1; i < source.size(); ++i) {
    const double bits = view_utility(u, model, source.camera(), source.sensor(i)).utility_bits;
    if (bits > best_bits) {
      best_bits = bits;
      best = i;
    }
  }
  EXPECT_EQ(plan.steps[1].view, best);
  EXPECT_NEAR(plan.steps[1].predicted_bits, best_bits, 1e-9 * best_bits);
}

TEST(Planner, MinimumBaselineAndBadInput) {
  AnalyticSource source;
  const MatchModel model;
  {
    Volume v;
    PlanConfig c = plan_config(3);
    c.utility.min_baseline_mm = 250.0;  // ring neighbours are 200 mm apart, the top view 280 mm from the ring
    const Plan plan = plan_views(source, {v.grid, v.psdf, v.integration}, model, c);
    for (size_t i = 0; i < plan.steps.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        EXPECT_GE((source.poses_[plan.steps[i].view].translation() - source.poses_[plan.steps[j].view].translation()).norm(),
                  250.0);
  }
  source.observed = 0;
  Volume v;
  const fusion::IntegrationConfig integration = v.integration;
  EXPECT_THROW(plan_views(source, {v.grid, v.psdf, integration}, model, plan_config(0)), Error);
  EXPECT_THROW(plan_views(source, {v.grid, v.psdf, integration}, model, plan_config(9)), Error);
  PlanConfig c = plan_config(2);
  c.start_view = 8;
  EXPECT_THROW(plan_views(source, {v.grid, v.psdf, integration}, model, c), Error);
  source.poses_[3].linear() *= 1.1;  // not rigid
  EXPECT_THROW(plan_views(source, {v.grid, v.psdf, integration}, model, plan_config(2)), Error);
  EXPECT_EQ(source.observed, 0);  // refused before any observation
}

}  // namespace
}  // namespace binfuse::nbv
