// realdata: binfuse TSDF on 50 real Kinect v1 frames (7-Scenes) against Open3D 0.16's
// VoxelBlockGrid with the same voxel size, truncation and block size.
#include <gtest/gtest.h>

#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/io/depth_sequence.h"
#include "mesh_distance.h"
#include "open3d_tsdf.h"
#include "test_support.h"

namespace binfuse {
namespace {

TEST(Realdata7Scenes, BinfuseTsdfMatchesOpen3dVoxelBlockGrid) {
  BINFUSE_REQUIRE_SHARED_DATA("rgbd/7scenes-frames-150-199");
  const auto sequence =
      io::open_depth_sequence(std::filesystem::path(BINFUSE_SOURCE_DIR) / "data/manifests/7scenes-frames-150-199.json");
  ASSERT_EQ(sequence->size(), 50u);
  const double voxel = 10.0, truncation = 30.0;

  fusion::SparseGrid<fusion::TsdfVoxel> grid(fusion::GridConfig{voxel, 8});
  fusion::IntegrationConfig config;
  config.truncation_mm = truncation;
  peers::Open3dTsdfConfig o3d_config;
  o3d_config.voxel_size_mm = voxel;
  o3d_config.truncation_mm = truncation;
  o3d_config.block_resolution = 8;
  o3d_config.weight_threshold = 1.0f;
  peers::Open3dVoxelBlockGrid open3d(o3d_config, sequence->camera(), 100000);
  for (size_t i = 0; i < sequence->size(); ++i) {
    const io::DepthFrame frame = sequence->load(i);
    fusion::integrate(grid, frame.depth_mm, sequence->camera(), frame.T_world_camera, config, fusion::TsdfPolicy{});
    open3d.integrate(frame.depth_mm, frame.T_world_camera);
  }
  const Mesh ours = fusion::extract_mesh(grid, fusion::TsdfSurface{1.0f});
  const Mesh theirs = open3d.extract_mesh();
  ASSERT_GT(ours.num_vertices(), 10000u);
  ASSERT_GT(theirs.num_vertices(), 10000u);
  const double a = test::mean_point_to_mesh_distance(ours.vertices, theirs);
  const double b = test::mean_point_to_mesh_distance(theirs.vertices, ours);
  RecordProperty("ours_to_open3d_mm", std::to_string(a));
  RecordProperty("open3d_to_ours_mm", std::to_string(b));
  std::cout << "binfuse -> Open3D " << a << " mm, Open3D -> binfuse " << b << " mm; vertices " << ours.num_vertices()
            << " vs " << theirs.num_vertices() << "\n";
  EXPECT_LT(0.5 * (a + b), 0.5 * voxel);
  // Similar amount of surface (same band allocation rule, same gate).
  EXPECT_NEAR(double(ours.num_vertices()) / double(theirs.num_vertices()), 1.0, 0.25);
}

}  // namespace
}  // namespace binfuse
