#include "binfuse/fusion/integrator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <numbers>
#include <set>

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

TEST(Integrator, EveryVoxelHoldsTheProjectiveDistanceOfItsCentre) {
  // One view of the demo bin from an oblique pose; every voxel of every allocated block against
  // its own projection computed here in double: nearest pixel, F = Z(u) - z_v, skipped below -t,
  // clamped at t. Block sizes 8 and 4 take the four-voxel projection path, 5 and 6 the scalar
  // one. Voxels whose projection lies within 1e-3 px of a pixel edge or whose F lies within
  // 1e-3 mm of -t may round either way and are not counted.
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const Pose pose = dome_poses(3, {0, 0, 0}, 450.0, 40.0)[1];
  const Camera camera{200.0, 200.0, 79.5, 59.5, 160, 120, 1.0};
  const DepthImage depth = scene.render_depth(camera, pose, {0.3, 11});
  const double t = 4.0;
  const Eigen::Isometry3d T_cw = pose.inverse();
  for (const int bs : {8, 4, 5, 6}) {
    SCOPED_TRACE(testing::Message() << "block size " << bs);
    SparseGrid<TsdfVoxel> grid(GridConfig{1.5, bs});
    IntegrationConfig config;
    config.truncation_mm = t;
    integrate(grid, depth, camera, pose, config, TsdfPolicy{});
    size_t checked = 0, updated = 0, wrong = 0;
    double worst = 0.0;
    for_each_voxel(grid, [](const TsdfVoxel&) { return true; },
                   [&](uint32_t, uint32_t, const Eigen::Vector3f& centre, const TsdfVoxel& vox) {
            const Eigen::Vector3d p = T_cw * centre.cast<double>();
            bool expect = false;
            double f = 0.0;
            bool ambiguous = false;
            if (p.z() > 0.0) {
              const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
              const double du = u + 0.5 - std::floor(u + 0.5), dv = v + 0.5 - std::floor(v + 0.5);
              ambiguous = std::min({du, 1.0 - du, dv, 1.0 - dv}) < 1e-3;
              if (u >= -0.5 && v >= -0.5 && u < camera.width - 0.5 && v < camera.height - 0.5) {
                const double zd = depth(static_cast<int>(v + 0.5), static_cast<int>(u + 0.5));
                if (zd > 0.0) {
                  f = zd - p.z();
                  ambiguous = ambiguous || std::abs(f + t) < 1e-3;
                  expect = f >= -t;
                }
              }
            }
            if (ambiguous) return;
            ++checked;
            updated += expect;
            if ((vox.weight == 1.0f) != expect) {
              ++wrong;
            } else if (expect) {
              worst = std::max(worst, std::abs(vox.sdf - std::min(f, t)));
            }
          });
    EXPECT_GT(updated, 5000u);
    EXPECT_GT(checked, updated);
    EXPECT_EQ(wrong, 0u);
    EXPECT_LT(worst, 1e-3);
    // And bit for bit what the scalar float expressions give (the four-voxel path claims the same
    // operations in the same order): every voxel, no tolerance, none left out.
    const Eigen::Isometry3f T = pose.inverse().cast<float>();
    const float vs = grid.voxel_size();
    const Eigen::Vector3f sx = T.linear().col(0) * vs, sy = T.linear().col(1) * vs, sz = T.linear().col(2) * vs;
    const auto fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
    const auto cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
    size_t mismatched = 0;
    for (size_t slot = 0; slot < grid.num_blocks(); ++slot) {
      const TsdfVoxel* block = grid.block(slot);
      const BlockIndex b = grid.block_indices()[slot];
      const Eigen::Vector3f p0 = T * grid.voxel_centre(b * bs);
      size_t local = 0;
      for (int z = 0; z < bs; ++z)
        for (int y = 0; y < bs; ++y) {
          Eigen::Vector3f p = p0 + sy * static_cast<float>(y) + sz * static_cast<float>(z);
          for (int x = 0; x < bs; ++x, ++local, p += sx) {
            TsdfVoxel expect;
            if (p.z() > 0.0f) {
              const float inv = 1.0f / p.z();
              const float u = fx * p.x() * inv + cx, v = fy * p.y() * inv + cy;
              if (u >= -0.5f && v >= -0.5f && u < static_cast<float>(camera.width) - 0.5f &&
                  v < static_cast<float>(camera.height) - 0.5f) {
                const float zd = depth(static_cast<int>(v + 0.5f), static_cast<int>(u + 0.5f));
                const float f = zd - p.z();
                if (zd > 0.0f && f >= -static_cast<float>(t)) TsdfPolicy{}.update(expect, std::min(f, static_cast<float>(t)), 0);
              }
            }
            mismatched += block[local].weight != expect.weight || block[local].sdf != expect.sdf;
          }
        }
    }
    EXPECT_EQ(mismatched, 0u);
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

// The touched-block search against two references on the same pixels: (1) the plain per-pixel
// Amanatides-Woo traversal it replaced (every segment walked, no shortcuts): the same keys; (2)
// brute force: every block whose box the segment [Z - t, Z + t] meets, by the slab test on the
// boxes shrunk and grown by 1e-9 block (so rounding on a face decides nothing): every block the
// segment surely crosses is found, and no block it surely misses.
struct Segment {
  Eigen::Vector3d a, b;  // block units
};

std::vector<Segment> pixel_segments(const DepthImage& depth, const Camera& camera, const Pose& pose,
                                    double truncation, double block_mm) {
  std::vector<Segment> out;
  const Eigen::Matrix3d R = pose.linear();
  const Eigen::Vector3d origin = pose.translation();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth(v, u);
      if (!(z > 0.0 && z <= 1e30)) continue;
      const Eigen::Vector3d ray = R * Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      const double z_near = std::max(z - truncation, 1e-3);
      out.push_back({(origin + z_near * ray) * (1.0 / block_mm), (origin + (z + truncation) * ray) * (1.0 / block_mm)});
    }
  return out;
}

std::set<uint64_t> reference_traversal(const std::vector<Segment>& segments) {
  std::set<uint64_t> keys;
  for (const Segment& s : segments) {
    Eigen::Vector3i cell(int(std::floor(s.a.x())), int(std::floor(s.a.y())), int(std::floor(s.a.z())));
    const Eigen::Vector3i last(int(std::floor(s.b.x())), int(std::floor(s.b.y())), int(std::floor(s.b.z())));
    const Eigen::Vector3d d = s.b - s.a;
    double t_max[3], t_delta[3];
    int step[3];
    for (int i = 0; i < 3; ++i) {
      const double inf = std::numeric_limits<double>::infinity();
      step[i] = d[i] > 0 ? 1 : d[i] < 0 ? -1 : 0;
      t_delta[i] = d[i] != 0 ? std::abs(1.0 / d[i]) : inf;
      t_max[i] = d[i] > 0 ? (std::floor(s.a[i]) + 1.0 - s.a[i]) / d[i]
                 : d[i] < 0 ? (s.a[i] - std::floor(s.a[i])) / -d[i]
                            : inf;
    }
    keys.insert(pack_block_index(cell));
    const int max_steps = 3 * (int(d.cwiseAbs().sum()) + 2);
    for (int n = 0; n < max_steps && cell != last; ++n) {
      int axis = 0;
      if (t_max[1] < t_max[axis]) axis = 1;
      if (t_max[2] < t_max[axis]) axis = 2;
      if (t_max[axis] > 1.0) break;
      cell[axis] += step[axis];
      t_max[axis] += t_delta[axis];
      keys.insert(pack_block_index(cell));
    }
  }
  return keys;
}

// Does segment a -> b meet the box [lo, hi]? (slab test)
bool segment_meets_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (d == 0.0) {
      if (a[i] < lo[i] || a[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d, tb = (hi[i] - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

void check_touched_blocks(const DepthImage& depth, const Camera& camera, const Pose& pose, double truncation,
                          double block_mm) {
  IntegrationConfig config;
  config.truncation_mm = truncation;
  size_t valid = 0;
  const std::vector<uint64_t> found = detail::touched_block_keys(depth, camera, pose, config, block_mm, valid);
  ASSERT_TRUE(std::is_sorted(found.begin(), found.end()));
  ASSERT_EQ(std::adjacent_find(found.begin(), found.end()), found.end());
  const auto segments = pixel_segments(depth, camera, pose, truncation, block_mm);
  EXPECT_EQ(valid, segments.size());
  const std::set<uint64_t> reference = reference_traversal(segments);
  EXPECT_EQ(std::vector<uint64_t>(reference.begin(), reference.end()), found);
  // integrate() hands the same keys to its caller (IntegrationStats::touched_block_keys).
  if (block_mm == 8.0) {
    SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 8});
    const IntegrationStats stats = integrate(grid, depth, camera, pose, config, TsdfPolicy{});
    EXPECT_EQ(stats.touched_block_keys, found);
    EXPECT_EQ(stats.touched_blocks, found.size());
  }

  std::set<uint64_t> surely, possibly;
  const double eps = 1e-9;
  for (const Segment& s : segments) {
    const Eigen::Vector3d lo = s.a.cwiseMin(s.b), hi = s.a.cwiseMax(s.b);
    for (int z = int(std::floor(lo.z() - 1e-6)); z <= int(std::floor(hi.z() + 1e-6)); ++z)
      for (int y = int(std::floor(lo.y() - 1e-6)); y <= int(std::floor(hi.y() + 1e-6)); ++y)
        for (int x = int(std::floor(lo.x() - 1e-6)); x <= int(std::floor(hi.x() + 1e-6)); ++x) {
          const Eigen::Vector3d c(x, y, z);
          const uint64_t key = pack_block_index(BlockIndex(x, y, z));
          if (segment_meets_box(s.a, s.b, c + Eigen::Vector3d::Constant(eps), c + Eigen::Vector3d::Constant(1 - eps)))
            surely.insert(key);
          if (segment_meets_box(s.a, s.b, c - Eigen::Vector3d::Constant(eps), c + Eigen::Vector3d::Constant(1 + eps)))
            possibly.insert(key);
        }
  }
  const std::set<uint64_t> got(found.begin(), found.end());
  size_t missing = 0, extra = 0;
  for (uint64_t k : surely) missing += got.count(k) == 0;
  for (uint64_t k : got) extra += possibly.count(k) == 0;
  EXPECT_EQ(missing, 0u) << "blocks the segments cross but the search left out";
  EXPECT_EQ(extra, 0u) << "blocks the search found that no segment reaches";
  EXPECT_GT(got.size(), 10u);
}

TEST(Integrator, TouchedBlocksEqualTraversalAndBruteForce) {
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const Camera camera{160.0, 160.0, 63.5, 47.5, 128, 96, 1.0};
  const auto poses = dome_poses(5, {0, 0, 0}, 450.0, 45.0);
  unsigned long long seed = 7;
  // (block edge, truncation) in mm: segments shorter than a block (the shortcut), about a block,
  // and several blocks long (the traversal), on block sizes that put faces everywhere.
  const std::vector<std::pair<double, double>> settings = {{16.0, 6.0}, {8.0, 4.0}, {4.0, 6.0}, {2.0, 9.0}, {5.3, 1.7}};
  for (const Pose& pose : poses) {
    const DepthImage depth = scene.render_depth(camera, pose, {0.5, seed++});
    for (const auto& [block_mm, truncation] : settings) {
      SCOPED_TRACE(testing::Message() << "block " << block_mm << " mm, truncation " << truncation << " mm");
      check_touched_blocks(depth, camera, pose, truncation, block_mm);
    }
  }
  // Segments that start exactly on block faces: integer depths on a fronto-parallel plane with the
  // camera on a block corner.
  DepthImage plane(camera.height, camera.width, 64.0f);
  check_touched_blocks(plane, camera, Pose::Identity(), 8.0, 8.0);
  check_touched_blocks(plane, camera, Pose::Identity(), 16.0, 8.0);
}

TEST(Integrator, ADepthBeyondTheGridsRangeIsAnErrorNotAWrappedBlock) {
  // 1e9 mm at 1 mm voxels, 8-voxel blocks: 1.25e8 blocks, past the +-2^20 a block key holds
  // (8.4e6 mm here). The keys would wrap to unrelated blocks; the search refuses the frame, naming
  // the depth and depth_max_mm, and ignoring such depths (depth_max_mm) fuses the rest.
  const Camera camera{100.0, 100.0, 15.5, 11.5, 32, 24, 1.0};
  DepthImage depth(camera.height, camera.width, 500.0f);
  depth(3, 4) = 1e9f;
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 8});
  IntegrationConfig config;
  config.truncation_mm = 3.0;
  try {
    integrate(grid, depth, camera, Pose::Identity(), config, TsdfPolicy{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1e+09 mm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("depth_max_mm"), std::string::npos) << e.what();
  }
  EXPECT_EQ(grid.num_blocks(), 0u);
  // At the edge: the central pixel's far end (z + t) / 8 mm just inside and just outside the range.
  const double edge_mm = static_cast<double>(kBlockCoordinateLimit) * 8.0;
  DepthImage edge(camera.height, camera.width, 0.0f);
  SparseGrid<TsdfVoxel> far_grid(GridConfig{1.0, 8});
  edge(12, 16) = static_cast<float>(edge_mm - 3.0 - 64.0);
  EXPECT_NO_THROW(integrate(far_grid, edge, camera, Pose::Identity(), config, TsdfPolicy{}));
  EXPECT_GT(far_grid.num_blocks(), 0u);
  edge(12, 16) = static_cast<float>(edge_mm - 3.0 + 64.0);
  EXPECT_THROW(integrate(far_grid, edge, camera, Pose::Identity(), config, TsdfPolicy{}), Error);
  config.depth_max_mm = 1e6;
  const IntegrationStats stats = integrate(grid, depth, camera, Pose::Identity(), config, TsdfPolicy{});
  EXPECT_EQ(stats.valid_pixels, static_cast<size_t>(camera.width * camera.height - 1));
  for (const BlockIndex& b : grid.block_indices()) EXPECT_GE(b.z(), 61);  // 497 mm / 8 mm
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

// Issue 16 item 3: the memory budget. The first view of a plane needs a known number of blocks;
// a budget below what the second view needs stops (or skips) exactly that view.
TEST(Integrator, MemoryBudgetStopsOrSkipsTheViewThatWouldExceedIt) {
  AnalyticScene scene;
  scene.add_plane({0, 0, 0}, {0, 0, 1});
  const auto poses = dome_poses(2, {0, 0, 0}, 300.0, 50.0);
  IntegrationConfig config;
  config.truncation_mm = 1.5;
  std::vector<DepthImage> depth;
  for (const Pose& p : poses) depth.push_back(scene.render_depth(kCamera, p, {0.0, 1}));
  // Unlimited: the blocks of both views.
  SparseGrid<TsdfVoxel> free(GridConfig{0.5, 8});
  integrate(free, depth[0], kCamera, poses[0], config, TsdfPolicy{});
  const size_t after_one = free.num_blocks(), bytes_after_one = free.memory_bytes();
  integrate(free, depth[1], kCamera, poses[1], config, TsdfPolicy{});
  const size_t after_two = free.num_blocks();
  ASSERT_GT(after_two, after_one);
  EXPECT_EQ(free.block_bytes(), 512 * sizeof(TsdfVoxel) + sizeof(BlockIndex) + sizeof(void*) + 24);
  // A budget between the two: the first view fits, the second does not.
  GridConfig tight{0.5, 8};
  tight.max_memory_mb = static_cast<double>(bytes_after_one + 1) / (1024.0 * 1024.0);
  SparseGrid<TsdfVoxel> stop(tight);
  EXPECT_FALSE(integrate(stop, depth[0], kCamera, poses[0], config, TsdfPolicy{}).skipped_over_budget);
  try {
    integrate(stop, depth[1], kCamera, poses[1], config, TsdfPolicy{});
    FAIL() << "the second view should exceed the budget";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "max_memory_mb");
    EXPECT_NE(std::string(e.what()).find("0.5 mm voxels"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(after_two - after_one) + " new blocks"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(stop.num_blocks(), after_one);  // nothing of the refused view was allocated
  tight.skip_views_over_budget = true;
  SparseGrid<TsdfVoxel> skip(tight);
  integrate(skip, depth[0], kCamera, poses[0], config, TsdfPolicy{});
  const IntegrationStats s = integrate(skip, depth[1], kCamera, poses[1], config, TsdfPolicy{});
  EXPECT_TRUE(s.skipped_over_budget);
  EXPECT_EQ(s.updated_voxels, 0u);
  EXPECT_EQ(skip.num_blocks(), after_one);
  // Exactly enough: both views fuse, as without a budget.
  tight = GridConfig{0.5, 8};
  tight.max_memory_mb =
      static_cast<double>(bytes_after_one + (after_two - after_one) * free.block_bytes()) / (1024.0 * 1024.0);
  SparseGrid<TsdfVoxel> enough(tight);
  for (size_t i = 0; i < 2; ++i) integrate(enough, depth[i], kCamera, poses[i], config, TsdfPolicy{});
  EXPECT_EQ(enough.num_blocks(), after_two);
  GridConfig bad;
  bad.max_memory_mb = -1.0;
  EXPECT_THROW(bad.validate(), Error);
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
