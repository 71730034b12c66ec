// The truth's visibility rule (SPEC §9, issue 13): a truth sample counts when, in one view, the
// left camera, the right camera and the projector see it. A constructed scene with exact, analytic
// regions: a floor plate (the object, label 1) and a wall (the "bin", label 0) standing on it,
// the sensor looking straight down. Every boundary below is computed from similar triangles, not
// by the code under test; the left camera's exact depth and mask are rendered here by an analytic
// ray-box caster.
#include "binfuse/eval/truth_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/sim/sim_writer.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

// World frame: z up, floor top at z = 0. The sensor's left camera is at height kD above the
// origin, looking down; its x axis is the world x axis. The right camera sits kBaseline along x,
// the projector kProjectorX along x (on the far side of the wall, so that the wall shadows floor
// that both cameras see).
constexpr double kD = 500.0, kBaseline = 100.0, kProjectorX = -150.0;
constexpr double kWallX0 = -60.0, kWallX1 = -40.0, kWallH = 50.0;
constexpr double kPlateX = 120.0, kPlateY = 60.0, kPlateT = 2.0;
constexpr double kSpacing = 0.25;  // SPEC's default: 16 samples per mm^2

struct Box {
  Eigen::Vector3d lo, hi;
  int label;
};
const Box kPlate{{-kPlateX, -kPlateY, -kPlateT}, {kPlateX, kPlateY, 0.0}, 1};
const Box kWall{{kWallX0, -80.0, 0.0}, {kWallX1, 80.0, kWallH}, 0};  // longer than the plate is wide

// Floor strip hidden by the wall from an eye at height kD above floor point x = s. Rays from a
// floor point x to the eye pass the wall's near face at height (distance to face) * kD / |x - s|;
// they are blocked when that is <= kWallH. An eye to the right of the wall hides [x_hidden, wall),
// an eye to its left hides (wall, x_hidden].
double hidden_edge_left_of_wall(double s) { return (kWallX0 * kD - kWallH * s) / (kD - kWallH); }
double hidden_edge_right_of_wall(double s) { return (kWallX1 * kD - kWallH * s) / (kD - kWallH); }

Mesh box_mesh(const Box& b) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(static_cast<float>((i & 1) ? b.hi.x() : b.lo.x()),
                            static_cast<float>((i & 2) ? b.hi.y() : b.lo.y()),
                            static_cast<float>((i & 4) ? b.hi.z() : b.lo.z()));
  // Two triangles per face (outward winding does not matter for the rule under test).
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Entry parameter of the ray o + t d into an axis-aligned box (slab method), or +inf.
double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

StereoRig test_rig() {
  StereoRig rig;
  rig.left = Camera{1000.0, 1000.0, 320.0, 240.0, 640, 480, 1.0};
  // The right principal point is shifted (as the Ensenso's) so that both images cover the same floor.
  rig.right = Camera{1000.0, 1000.0, 320.0 + 1000.0 * kBaseline / kD, 240.0, 640, 480, 1.0};
  rig.baseline_mm = kBaseline;
  rig.depth_unit_mm = 0.03125;
  return rig;
}

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The left camera looking straight down: camera x = world x, y = -world y, z = -world z.
Pose left_pose() {
  Pose T = translation(0.0, 0.0, kD);
  T.linear() = Eigen::Matrix3d(Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
  return T;
}

// Writes the scene in the simulator's layout: ROBI folders, the plate as the object model, the wall
// as Sim/bin.stl, Sim/scene.json with the true pose and the projector pose, the left camera's exact
// depth and mask.
std::filesystem::path write_scene(const std::filesystem::path& root) {
  const StereoRig rig = test_rig();
  const Pose T_world_left = left_pose();
  DepthImage depth(rig.left.height, rig.left.width, 0.0f);
  LabelImage labels(rig.left.height, rig.left.width, -1);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d d = T_world_left.linear() * Eigen::Vector3d((u - rig.left.cx) / rig.left.fx,
                                                                        (v - rig.left.cy) / rig.left.fy, 1.0);
      const Eigen::Vector3d o = T_world_left.translation();
      const double tp = ray_box(o, d, kPlate), tw = ray_box(o, d, kWall);
      const double t = std::min(tp, tw);
      if (!std::isfinite(t)) continue;
      depth(v, u) = static_cast<float>(t);  // d has camera z = 1, so t is the depth
      labels(v, u) = tp < tw ? kPlate.label : kWall.label;
    }
  io::RobiWriter writer(root, "Plate", 1, true);
  writer.write_cameras(rig);
  const GrayImage grey(rig.left.height, rig.left.width, uint8_t{128});
  writer.write_view("view_0", T_world_left, T_world_left * translation(kBaseline, 0, 0), depth, grey, grey, {}, {});
  writer.write_objects({{"Object_1", Pose::Identity()}});
  sim::write_sim_view(writer.scene_dir(), "view_0", depth, labels,
                      cv::Mat_<uint8_t>(depth.size(), uint8_t{1}), rig.depth_unit_mm);
  sim::write_stl(root / "Object_models" / "Plate.stl", box_mesh(kPlate));
  sim::write_stl(writer.scene_dir() / "Sim" / "bin.stl", box_mesh(kWall));
  nlohmann::json view = nlohmann::json::object();
  view["name"] = "view_0";
  view["T_world_left_true"] = io::pose_to_json(T_world_left);
  nlohmann::json scene = nlohmann::json::object();
  scene["views"] = nlohmann::json::array({view});
  scene["T_left_projector"] = io::pose_to_json(translation(kProjectorX, 0, 0));
  sim::write_sim_json(writer.scene_dir(), "scene.json", scene);
  writer.finish();
  return writer.scene_dir();
}

TruthSurface truth_of(const std::filesystem::path& scene_dir, TruthVisibility rule) {
  TruthConfig c;
  c.sample_spacing_mm = kSpacing;
  c.visibility = rule;
  return load_truth(io::read_robi_scene(scene_dir), {0}, c);
}

// A sample of the plate's top face (not of its sides, whose samples near the top edge have z ~ 0).
bool on_top(const Eigen::Vector3f& p) {
  return std::abs(p.z()) < 1e-4f && std::abs(p.x()) < kPlateX - 1e-3 && std::abs(p.y()) < kPlateY - 1e-3;
}

struct Regions {
  // Floor strips along x (each spans the plate's width): boundaries from similar triangles.
  double right_hidden = hidden_edge_left_of_wall(kBaseline);        // right camera hides [this, wall)
  double left_hidden = hidden_edge_left_of_wall(0.0);               // left camera hides [this, wall)
  double projector_shadow = hidden_edge_right_of_wall(kProjectorX);  // projector shadows (wall, this]
};

TEST(TruthSensorVisibility, TheRegionsAreWhatTheGeometrySays) {
  // Independent numbers for the constants above: k = D / (D - h) = 10 / 9.
  const Regions r;
  EXPECT_NEAR(r.right_hidden, -77.7778, 1e-4);
  EXPECT_NEAR(r.left_hidden, -66.6667, 1e-4);
  EXPECT_NEAR(r.projector_shadow, -27.7778, 1e-4);
}

TEST(TruthSensorVisibility, ShadowAndRightCameraOcclusionLeaveTheTruthOnlyUnderTheNewRule) {
  test::TempDir dir;
  const auto scene_dir = write_scene(dir.path());
  const TruthSurface old_rule = truth_of(scene_dir, TruthVisibility::left);
  const TruthSurface new_rule = truth_of(scene_dir, TruthVisibility::sensor);
  const Regions r;

  // Analytic areas of the plate top (240 x 120 mm): the old rule loses the wall's footprint and the
  // strip the left camera cannot see; the new rule also the right camera's strip and the shadow.
  const double width = 2 * kPlateY;
  const double old_area = (2 * kPlateX - (kWallX0 - r.left_hidden) - (kWallX1 - kWallX0)) * width;
  const double new_area = old_area - ((r.left_hidden - r.right_hidden) + (r.projector_shadow - kWallX1)) * width;
  EXPECT_NEAR(old_area, 25600.0, 1e-6);
  EXPECT_NEAR(new_area, 22800.0, 1e-6);
  const double per_mm2 = 1.0 / (kSpacing * kSpacing);
  const double drawn_top = 2 * kPlateX * width * per_mm2;  // 460800
  auto count_top = [](const TruthSurface& t) {
    return static_cast<double>(std::count_if(t.samples.begin(), t.samples.end(), on_top));
  };
  // Sampling noise: the top's samples are uniform, so a region's count is binomial.
  auto sigma = [&](double area) {
    const double p = area / (2 * kPlateX * width);
    return std::sqrt(drawn_top * p * (1 - p));
  };
  const double new_expected = new_area * per_mm2;  // 364800
  EXPECT_NEAR(count_top(new_rule), new_expected, 4 * sigma(new_area)) << "new rule, plate top";
  // The old rule's left test looks at the 3x3 pixels around the projection, so it also accepts floor
  // up to 1.5 pixels (0.75 mm here) into the two strips whose edge the left camera sees: the edge
  // of its own occlusion and the wall's right foot.
  const double old_expected = old_area * per_mm2;  // 409600
  const double lenient = 2 * 0.75 * width * per_mm2;
  EXPECT_GE(count_top(old_rule), old_expected - 4 * sigma(old_area)) << "old rule, plate top";
  EXPECT_LE(count_top(old_rule), old_expected + lenient + 4 * sigma(old_area)) << "old rule, plate top";
  // Tighter, free of the sampling noise: the drawn samples (the same seed draws the same points)
  // that lie in the analytic regions. The new rule's edges are exact rays, so only samples within
  // a few hundredths of a mm of an edge may differ (16 / mm^2 x 120 mm x 0.02 mm x 2 edges = 77).
  std::vector<Eigen::Vector3f> drawn;
  std::vector<int32_t> drawn_labels;
  sample_surface(box_mesh(kPlate), std::vector<int32_t>(12, 1), kSpacing, TruthConfig{}.seed, drawn, drawn_labels);
  ASSERT_EQ(drawn.size(), new_rule.samples_drawn);
  double drawn_new = 0, drawn_old = 0, drawn_lit = 0;
  for (const auto& p : drawn) {
    if (!on_top(p)) continue;
    const double x = p.x();
    const bool all_three = x < r.right_hidden || x > r.projector_shadow;
    drawn_new += all_three;
    drawn_old += all_three || (x < r.left_hidden) || (x > kWallX1 && x <= r.projector_shadow);
    drawn_lit += all_three || (x < r.left_hidden);
  }
  EXPECT_NEAR(count_top(new_rule), drawn_new, 80.0) << "new rule against the drawn samples in the analytic regions";
  EXPECT_GE(count_top(old_rule), drawn_old - 80.0);
  EXPECT_LE(count_top(old_rule), drawn_old + lenient);
  // The sensor rule's stages (over all samples, sides and bottom included): the left camera's exact
  // ray keeps the old rule's analytic set without its pixel leniency and without the plate's sides,
  // the projector then drops its shadow.
  EXPECT_NEAR(static_cast<double>(new_rule.samples_seen_left_exact), drawn_old, 80.0);
  EXPECT_NEAR(static_cast<double>(new_rule.samples_lit), drawn_lit, 80.0);
  EXPECT_EQ(old_rule.samples_seen_left, old_rule.samples.size());
  EXPECT_EQ(new_rule.samples_seen_left, old_rule.samples.size()) << "both runs see the same left-camera set";
  EXPECT_EQ(new_rule.samples_drawn, old_rule.samples_drawn);

  // Region by region, 1 mm away from every boundary: all or nothing, under each rule.
  struct Strip {
    const char* name;
    double x0, x1;
    bool old_kept, new_kept;
  };
  const Strip strips[] = {
      {"seen by all three (left of the wall)", -kPlateX, r.right_hidden, true, true},
      {"hidden from the right camera only", r.right_hidden, r.left_hidden, true, false},
      {"hidden from the left camera", r.left_hidden, kWallX0, false, false},
      {"under the wall", kWallX0, kWallX1, false, false},
      {"in the projector's shadow only", kWallX1, r.projector_shadow, true, false},
      {"seen by all three (right of the wall)", r.projector_shadow, kPlateX, true, true},
  };
  for (const Strip& s : strips) {
    auto in_strip = [&](const Eigen::Vector3f& p) { return on_top(p) && p.x() > s.x0 + 1.0 && p.x() < s.x1 - 1.0; };
    const double expected = (s.x1 - s.x0 - 2.0) * width * per_mm2;
    const auto old_n = static_cast<double>(std::count_if(old_rule.samples.begin(), old_rule.samples.end(), in_strip));
    const auto new_n = static_cast<double>(std::count_if(new_rule.samples.begin(), new_rule.samples.end(), in_strip));
    const double tol = 4 * std::sqrt(expected) + 1;
    EXPECT_NEAR(old_n, s.old_kept ? expected : 0.0, s.old_kept ? tol : 0.0) << s.name << ", old rule";
    EXPECT_NEAR(new_n, s.new_kept ? expected : 0.0, s.new_kept ? tol : 0.0) << s.name << ", new rule";
  }

  // The new rule's edges are exact rays: the last kept sample before the right camera's strip and
  // the first after the shadow lie within 0.02 mm of the analytic edges (16 samples / mm^2 put
  // about 40 samples in every 0.02 mm wide band).
  float last_before = -1e9f, first_after = 1e9f;
  for (const auto& p : new_rule.samples) {
    if (!on_top(p)) continue;
    if (p.x() < kWallX0) last_before = std::max(last_before, p.x());
    if (p.x() > kWallX1) first_after = std::min(first_after, p.x());
  }
  EXPECT_NEAR(last_before, r.right_hidden, 0.02);
  EXPECT_NEAR(first_after, r.projector_shadow, 0.02);

  // A sample that all three see is counted: the one nearest the middle of the right-hand strip.
  const Eigen::Vector3f middle(static_cast<float>((r.projector_shadow + kPlateX) / 2), 0.0f, 0.0f);
  float nearest = 1e9f;
  for (const auto& p : new_rule.samples) nearest = std::min(nearest, (p - middle).norm());
  EXPECT_LT(nearest, 0.5f);

  // Faces the left camera does not see head-on: the plate's sides (within the 1 mm depth tolerance of
  // the top edge) pass the old rule's pixel test, but no eye sees them from the measured side, so
  // the new rule has none; the plate's bottom is in neither.
  const auto off_top = [](const Eigen::Vector3f& p) { return p.z() < -1e-4f; };
  EXPECT_GT(std::count_if(old_rule.samples.begin(), old_rule.samples.end(), off_top), 0);
  EXPECT_EQ(std::count_if(new_rule.samples.begin(), new_rule.samples.end(), off_top), 0);
  EXPECT_NE(new_rule.sensor_poses_source.find("Sim/scene.json T_left_projector"), std::string::npos)
      << new_rule.sensor_poses_source;
  EXPECT_NE(new_rule.sensor_poses_source.find("cam_pose"), std::string::npos) << new_rule.sensor_poses_source;
}

TEST(TruthSensorVisibility, ConfigNamesTheRule) {
  EXPECT_EQ(truth_visibility_from_string("left", "test"), TruthVisibility::left);
  EXPECT_EQ(truth_visibility_from_string("sensor", "test"), TruthVisibility::sensor);
  EXPECT_THROW(truth_visibility_from_string("right", "--truth-visibility"), Error);
  TruthConfig c;
  EXPECT_EQ(c.visibility, TruthVisibility::sensor) << "SPEC §9's rule is the default";
  c.ray_offset_mm = -1.0;
  EXPECT_THROW(c.validate(), Error);
}

// F6 (docs/reliability.md): a spacing that would draw more than kMaxTruthSamples is refused from the
// labelled area, before anything is allocated (--sample-spacing-mm 1e-5 used to end in
// std::bad_alloc); the fix names a spacing that fits.
TEST(TruthSampling, ASpacingThatWouldDrawTooManySamplesIsRefusedBeforeAllocating) {
  Mesh square;  // 100 x 100 mm: 1e4 mm^2, plus an unlabelled triangle of 1e6 mm^2 that is not sampled
  square.vertices = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}, {0, 0, 1}, {2000, 0, 1}, {0, 1000, 1}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  const std::vector<int32_t> labels = {1, 1, 0};
  std::vector<Eigen::Vector3f> samples;
  std::vector<int32_t> sample_labels;
  // The limit is reached at sqrt(1e4 / kMaxTruthSamples) = 0.0141 mm.
  const double finest = std::sqrt(1e4 / static_cast<double>(kMaxTruthSamples));
  for (const double spacing : {1e-5, 1e-300, 0.99 * finest}) {
    try {
      sample_surface(square, labels, spacing, 1, samples, sample_labels);
      ADD_FAILURE() << "spacing " << spacing << " mm was accepted: " << samples.size() << " samples";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "sample_spacing_mm");
      EXPECT_NE(e.problem().find("10000 mm^2"), std::string::npos) << e.what();
      EXPECT_NE(e.fix().find("0.25 mm"), std::string::npos) << e.what();
      EXPECT_NE(e.fix().find("no less than 0.015 mm"), std::string::npos) << e.what();  // rounded up: it fits
    }
    EXPECT_TRUE(samples.empty());
    EXPECT_EQ(samples.capacity(), 0u);  // nothing was allocated
  }
  sample_surface(square, labels, 0.1, 1, samples, sample_labels);  // 100 per mm^2: well inside the limit
  EXPECT_NEAR(static_cast<double>(samples.size()), 1e6, 2.0);
  sample_surface(square, labels, 0.25, 1, samples, sample_labels);  // 16 per mm^2
  EXPECT_NEAR(static_cast<double>(samples.size()), 160000.0, 2.0);
  EXPECT_EQ(sample_labels.size(), samples.size());
}

}  // namespace
}  // namespace binfuse::eval
