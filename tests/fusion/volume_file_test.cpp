#include "binfuse/fusion/volume_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "test_support.h"

namespace binfuse::fusion {
namespace {

const Camera kCamera{300.0, 300.0, 79.5, 59.5, 160, 120, 1.0};

template <typename Voxel>
void expect_identical(const SparseGrid<Voxel>& a, const SparseGrid<Voxel>& b) {
  ASSERT_EQ(a.num_blocks(), b.num_blocks());
  ASSERT_EQ(a.block_size(), b.block_size());
  ASSERT_EQ(a.voxel_size(), b.voxel_size());
  for (size_t s = 0; s < a.num_blocks(); ++s) {
    ASSERT_EQ(a.block_indices()[s], b.block_indices()[s]);
    ASSERT_EQ(std::memcmp(a.block(s), b.block(s), a.voxels_per_block() * sizeof(Voxel)), 0);
  }
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

TEST(VolumeFile, TsdfRoundTripIsBitExactAndResumesFusion) {
  const AnalyticScene scene = AnalyticScene::demo_bin();
  const auto poses = dome_poses(4, {0, 0, 0}, 450.0);
  IntegrationConfig config;
  config.truncation_mm = 6.0;
  SparseGrid<TsdfVoxel> all(GridConfig{2.0, 8}), half(GridConfig{2.0, 8});
  for (size_t i = 0; i < poses.size(); ++i) {
    const DepthImage d = scene.render_depth(kCamera, poses[i], {0.2, i + 1});
    integrate(all, d, kCamera, poses[i], config, TsdfPolicy{});
    if (i < 2) integrate(half, d, kCamera, poses[i], config, TsdfPolicy{});
  }
  test::TempDir dir;
  save_volume(dir / "half.bfv", half, "tsdf", 6.0);
  VolumeHeader header;
  SparseGrid<TsdfVoxel> loaded = load_volume<TsdfVoxel>(dir / "half.bfv", header);
  EXPECT_EQ(header.method, "tsdf");
  EXPECT_EQ(header.truncation_mm, 6.0);
  EXPECT_EQ(header.num_blocks, half.num_blocks());
  expect_identical(half, loaded);
  // Fusing the remaining views into the loaded volume equals fusing all views at once.
  for (size_t i = 2; i < poses.size(); ++i)
    integrate(loaded, scene.render_depth(kCamera, poses[i], {0.2, i + 1}), kCamera, poses[i], config, TsdfPolicy{});
  expect_identical(all, loaded);
}

TEST(VolumeFile, PsdfRoundTripAndVoxelTypeCheck) {
  SparseGrid<PsdfVoxel> grid(GridConfig{0.5, 4});
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int b = 0; b < 5; ++b) {
    const uint32_t s = grid.allocate_block({b, -b, 2 * b});
    for (size_t i = 0; i < grid.voxels_per_block(); ++i) grid.block(s)[i] = {u(rng), u(rng), u(rng), u(rng), 3};
  }
  test::TempDir dir;
  save_volume(dir / "p.bfv", grid, "psdf", 1.5);
  VolumeHeader header;
  expect_identical(grid, load_volume<PsdfVoxel>(dir / "p.bfv", header));
  EXPECT_THROW(load_volume<TsdfVoxel>(dir / "p.bfv", header), Error);
}

TEST(VolumeFile, DamagedFilesAreRefused) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  for (int b = 0; b < 3; ++b) grid.allocate_block({b, 0, 0});
  grid.block(1)[5] = {0.5f, 2.0f};
  test::TempDir dir;
  save_volume(dir / "v.bfv", grid, "tsdf", 3.0);
  const std::string good = read_all(dir / "v.bfv");
  VolumeHeader header;
  auto expect_refused = [&](const std::string& bytes, const std::string& expected) {
    write_all(dir / "bad.bfv", bytes);
    try {
      load_volume<TsdfVoxel>(dir / "bad.bfv", header);
      ADD_FAILURE() << "accepted a damaged file (" << expected << ")";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.bfv"), std::string::npos) << e.what();
    }
  };
  // Every truncation is refused.
  for (size_t n = 0; n < good.size(); n += 97) expect_refused(good.substr(0, n), "");
  expect_refused(good.substr(0, good.size() - 1), "");
  // A flipped voxel byte fails the checksum.
  std::string flipped = good;
  flipped[good.size() - 20] = static_cast<char>(flipped[good.size() - 20] ^ 0x10);
  expect_refused(flipped, "checksum");
  std::string magic = good;
  magic[0] = 'X';
  expect_refused(magic, "not a binfuse volume");
  expect_refused(good + "extra", "");
  EXPECT_THROW(load_volume<TsdfVoxel>(dir / "missing.bfv", header), Error);
}

}  // namespace
}  // namespace binfuse::fusion
