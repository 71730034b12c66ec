#include "binfuse/fusion/integrator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <numbers>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/parallel.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"

namespace binfuse::fusion {
namespace {

const Camera kCamera{400.0, 400.0, 159.5, 119.5, 320, 240, 1.0};

// Poses on a Fibonacci sphere around `target`: every side of the object is seen.
std::vector<Pose> sphere_poses(int n, const Eigen::Vector3d& target, double distance) {
  std::vector<Pose> poses;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - y * y);
    const Eigen::Vector3d dir(r * std::cos(golden * i), y, r * std::sin(golden * i));
    const Eigen::Vector3d up = std::abs(dir.z()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
    poses.push_back(look_at(target + distance * dir, target, up));
  }
  return poses;
}

SparseGrid<TsdfVoxel> fuse(const AnalyticScene& scene, const std::vector<Pose>& poses, double voxel,
                           double truncation, double noise = 0.0, const Camera& camera = kCamera) {
  SparseGrid<TsdfVoxel> grid(GridConfig{voxel, 8});
  IntegrationConfig config;
  config.truncation_mm = truncation;
  unsigned long long seed = 1;
  for (const Pose& pose : poses) {
    const DepthImage depth = scene.render_depth(camera, pose, {noise, seed++});
    integrate(grid, depth, camera, pose, config, TsdfPolicy{});
  }
  return grid;
}

size_t boundary_edges(const Mesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (const Triangle& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[static_cast<size_t>(i)], b = t[static_cast<size_t>((i + 1) % 3)];
      uses[{std::min(a, b), std::max(a, b)}]++;
    }
  size_t n = 0;
  for (const auto& [e, c] : uses) n += c == 1;
  return n;
}

TEST(Integrator, ExactSphereGivesAccurateClosedSurface) {
  AnalyticScene scene;
  scene.add_sphere({0, 0, 0}, 30.0);
  const auto grid = fuse(scene, sphere_poses(40, {0, 0, 0}, 250.0), 1.0, 3.0);
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  ASSERT_GT(mesh.num_vertices(), 1000u);
  double sum = 0.0, worst = 0.0;
  for (const auto& v : mesh.vertices) {
    const double e = std::abs(double(v.norm()) - 30.0);
    sum += e;
    worst = std::max(worst, e);
  }
  EXPECT_LT(sum / double(mesh.num_vertices()), 0.1);  // mean error < 0.1 voxel
  EXPECT_LT(worst, 0.5);
  EXPECT_NEAR(mesh.surface_area() / (4.0 * std::numbers::pi * 900.0), 1.0, 0.02);
  EXPECT_EQ(boundary_edges(mesh), 0u);  // watertight
}

TEST(Integrator, ExactBoxAreaAndDistance) {
  AnalyticScene scene;
  Pose box = Pose::Identity();
  box.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  scene.add_box(box, {20, 15, 10});
  const auto grid = fuse(scene, sphere_poses(40, {0, 0, 0}, 250.0), 1.0, 3.0);
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  double sum = 0.0;
  for (const auto& v : mesh.vertices) sum += std::abs(scene.signed_distance(v.cast<double>()));
  EXPECT_LT(sum / double(mesh.num_vertices()), 0.15);
  const double area = 2.0 * (40 * 30 + 40 * 20 + 30 * 20);
  EXPECT_NEAR(mesh.surface_area() / area, 1.0, 0.03);
  EXPECT_EQ(boundary_edges(mesh), 0u);
}

TEST(Integrator, PlaneFromSeveralPosesLiesOnThePlane) {
  AnalyticScene scene;
  scene.add_plane({0, 0, 0}, {0, 0, 1});
  const auto poses = dome_poses(9, {0, 0, 0}, 300.0, 50.0);
  // Pixel footprint 0.375 mm at 300 mm, below the 0.5 mm voxel, as for the Ensenso at 450 mm.
  const Camera fine{800.0, 800.0, 319.5, 239.5, 640, 480, 1.0};
  const auto grid = fuse(scene, poses, 0.5, 1.5, 0.0, fine);
  const Mesh mesh = extract_mesh(grid, TsdfSurface{});
  ASSERT_GT(mesh.num_vertices(), 1000u);
  // Where every view sees the plane the zero crossing is exact; at the frustum rims voxels seen
  // by different subsets of oblique views mix projective distances of different scale (a known
  // property of projective TSDF), so the check stays inside the region all views cover.
  double worst = 0.0, sum = 0.0;
  size_t checked = 0;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const auto& v = mesh.vertices[i];
    if (std::abs(v.x()) > 40.0f || std::abs(v.y()) > 40.0f) continue;
    ++checked;
    worst = std::max(worst, double(std::abs(v.z())));
    sum += std::abs(v.z());
    EXPECT_GT(mesh.normals[i].z(), 0.99f);  // towards the cameras
  }
  EXPECT_GT(checked, 10000u);
  // Nearest-pixel lookup on oblique views errs by up to half a pixel's depth change per view.
  EXPECT_LT(sum / double(checked), 0.03);
  EXPECT_LT(worst, 0.1);
}

TEST(Integrator, HandComputedVoxelValues) {
  // A fronto-parallel plane at depth 100 mm seen by one camera at the origin: every observed voxel
  // on the optical axis holds F = 100 - z_v, clamped to t, skipped below -t.
  AnalyticScene scene;
  scene.add_plane({0, 0, 100}, {0, 0, -1});
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 8});
  IntegrationConfig config;
  config.truncation_mm = 2.0;
  const Pose identity = Pose::Identity();
  const auto stats = integrate(grid, scene.render_depth(kCamera, identity), kCamera, identity, config, TsdfPolicy{});
  EXPECT_EQ(stats.valid_pixels, 320u * 240u);
  for (int k = 90; k < 110; ++k) {
    const TsdfVoxel* v = grid.find_voxel({0, 0, k});
    const double z = k + 0.5;
    const double f = 100.0 - z;
    if (v == nullptr) {
      EXPECT_GT(std::abs(f), 2.0) << "voxel z=" << z << " in the band was not allocated";
      continue;
    }
    if (f < -2.0) {
      EXPECT_EQ(v->weight, 0.0f) << z;
    } else {
      EXPECT_EQ(v->weight, 1.0f) << z;
      EXPECT_FLOAT_EQ(v->sdf, static_cast<float>(std::min(f, 2.0))) << z;
    }
  }
}

TEST(Integrator, IdenticalForOneAndTwoThreads) {
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const auto poses = dome_poses(6, {0, 0, 0}, 450.0);
  auto run = [&](int threads) {
    ThreadLimit limit(threads);
    return fuse(scene, poses, 2.0, 6.0, 0.3);
  };
  const auto a = run(1);
  const auto b = run(2);
  ASSERT_EQ(a.num_blocks(), b.num_blocks());
  for (size_t s = 0; s < a.num_blocks(); ++s) {
    ASSERT_EQ(a.block_indices()[s], b.block_indices()[s]);
    ASSERT_EQ(std::memcmp(a.block(s), b.block(s), a.voxels_per_block() * sizeof(TsdfVoxel)), 0);
  }
  Mesh ma, mb;
  {
    ThreadLimit limit(1);
    ma = extract_mesh(a, TsdfSurface{});
  }
  {
    ThreadLimit limit(2);
    mb = extract_mesh(b, TsdfSurface{});
  }
  ASSERT_EQ(ma.num_vertices(), mb.num_vertices());
  ASSERT_EQ(ma.triangles, mb.triangles);
  ASSERT_EQ(ma.vertices, mb.vertices);
}

TEST(Integrator, PsdfRunsInTheSameEngineAndMeshesWithAttributes) {
  AnalyticScene scene;
  scene.add_sphere({0, 0, 0}, 30.0);
  SparseGrid<PsdfVoxel> grid(GridConfig{1.0, 8});
  IntegrationConfig config;
  config.truncation_mm = 3.0;
  PsdfConfig psdf;
  psdf.truncation_mm = 3.0;
  const FloatImage sigma(kCamera.height, kCamera.width, 0.3f), pi(kCamera.height, kCamera.width, 0.9f);
  const PsdfPolicy policy(psdf, sigma, pi);
  for (const Pose& pose : sphere_poses(40, {0, 0, 0}, 250.0))
    integrate(grid, scene.render_depth(kCamera, pose), kCamera, pose, config, policy);
  const Mesh mesh = extract_mesh(grid, PsdfSurface{1.0f, 0.5f});
  ASSERT_GT(mesh.num_vertices(), 1000u);
  double sum = 0.0;
  for (const auto& v : mesh.vertices) sum += std::abs(double(v.norm()) - 30.0);
  EXPECT_LT(sum / double(mesh.num_vertices()), 0.1);
  ASSERT_EQ(mesh.vertex_attributes.at("sigma").size(), mesh.num_vertices());
  ASSERT_EQ(mesh.vertex_attributes.at("inlier_probability").size(), mesh.num_vertices());
  for (float p : mesh.vertex_attributes.at("inlier_probability")) EXPECT_GT(p, 0.5f);
  // Several views shrink sigma below the single-view tau of 0.3 mm.
  double mean_sigma = 0.0;
  for (float s : mesh.vertex_attributes.at("sigma")) mean_sigma += s;
  EXPECT_LT(mean_sigma / double(mesh.num_vertices()), 0.2);
  // A gate no voxel passes gives an empty mesh.
  EXPECT_EQ(extract_mesh(grid, PsdfSurface{1e-4f, 0.5f}).num_vertices(), 0u);
}

TEST(Integrator, BadInputIsRefusedWithClearErrors) {
  SparseGrid<TsdfVoxel> grid;
  IntegrationConfig config;
  DepthImage wrong_size(10, 10, 100.0f);
  EXPECT_THROW(integrate(grid, wrong_size, kCamera, Pose::Identity(), config, TsdfPolicy{}), Error);
  DepthImage depth(kCamera.height, kCamera.width, 100.0f);
  Pose scaled = Pose::Identity();
  scaled.matrix()(0, 0) = 2.0;
  EXPECT_THROW(integrate(grid, depth, kCamera, scaled, config, TsdfPolicy{}), Error);
  config.truncation_mm = 0.0;
  EXPECT_THROW(integrate(grid, depth, kCamera, Pose::Identity(), config, TsdfPolicy{}), Error);
  // NaN, negative, zero and infinite depths are no measurement: nothing is allocated.
  config.truncation_mm = 1.5;
  DepthImage bad(kCamera.height, kCamera.width, std::nanf(""));
  bad(0, 0) = -5.0f;
  bad(0, 1) = 0.0f;
  bad(0, 2) = std::numeric_limits<float>::infinity();
  const auto stats = integrate(grid, bad, kCamera, Pose::Identity(), config, TsdfPolicy{});
  EXPECT_EQ(stats.valid_pixels, 0u);
  EXPECT_EQ(grid.num_blocks(), 0u);
}

}  // namespace
}  // namespace binfuse::fusion
