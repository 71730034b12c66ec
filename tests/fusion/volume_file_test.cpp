#include "binfuse/fusion/volume_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/core/hash.h"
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

// Version 2 records the update settings (volume_parameters.h) byte for byte; a version-1 file (the
// same layout without the parameter list) still loads, with no parameters.
TEST(VolumeFile, ParametersRoundTripAndVersionOneStillLoads) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  for (int b = 0; b < 3; ++b) grid.allocate_block({b, 1, -b});
  grid.block(2)[7] = {-0.25f, 4.0f};
  test::TempDir dir;
  const std::map<std::string, std::string> parameters{{"max_weight", "0"}, {"sdf_distance", "incidence"},
                                                      {"max_incidence_deg", "75.5"}};
  save_volume(dir / "v2.bfv", grid, "tsdf", 3.0, parameters);
  VolumeHeader header;
  expect_identical(grid, load_volume<TsdfVoxel>(dir / "v2.bfv", header));
  EXPECT_EQ(header.parameters, parameters);
  // The version-1 layout of the same volume: version 1, no parameter count or list, checksum redone.
  save_volume(dir / "none.bfv", grid, "tsdf", 3.0);
  std::string v1 = read_all(dir / "none.bfv");
  const size_t count_at = 8 + 4 + 4 + 4 + 4 + 4 + 8 + 8;  // magic, version, "tsdf" and its length, ..., truncation
  uint32_t count = 99;
  std::memcpy(&count, v1.data() + count_at, sizeof count);
  ASSERT_EQ(count, 0u);
  v1.erase(count_at, 4);
  v1.resize(v1.size() - 8);
  const uint32_t one = 1;
  std::memcpy(v1.data() + 8, &one, sizeof one);
  const uint64_t sum = fnv1a(v1.data(), v1.size());
  v1.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  write_all(dir / "v1.bfv", v1);
  header.parameters = parameters;
  expect_identical(grid, load_volume<TsdfVoxel>(dir / "v1.bfv", header));
  EXPECT_TRUE(header.parameters.empty());
  EXPECT_EQ(header.truncation_mm, 3.0);
  // Names and values over the limits are refused when written, so every file written can be read.
  EXPECT_THROW(save_volume(dir / "x.bfv", grid, "tsdf", 3.0, {{"", "1"}}), Error);
  EXPECT_THROW(save_volume(dir / "x.bfv", grid, "tsdf", 3.0, {{std::string(65, 'k'), "1"}}), Error);
  EXPECT_THROW(save_volume(dir / "x.bfv", grid, "tsdf", 3.0, {{"k", std::string(257, 'v')}}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.bfv"));
}

TEST(VolumeFile, DamagedFilesAreRefused) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  for (int b = 0; b < 3; ++b) grid.allocate_block({b, 0, 0});
  grid.block(1)[5] = {0.5f, 2.0f};
  test::TempDir dir;
  save_volume(dir / "v.bfv", grid, "tsdf", 3.0, {{"max_weight", "0"}, {"sdf_distance", "projective"}});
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
  // A parameter name length past the limit (checksum redone, so only the length check can catch it).
  std::string long_key = good.substr(0, good.size() - 8);
  const size_t key_length_at = 8 + 4 + 4 + 4 + 4 + 4 + 8 + 8 + 4;
  const uint32_t huge = 1000;
  std::memcpy(long_key.data() + key_length_at, &huge, sizeof huge);
  const uint64_t sum = fnv1a(long_key.data(), long_key.size());
  long_key.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  expect_refused(long_key, "implausible parameter name length");
  // The same for the count and a value's length: each field rewritten in a valid file and the
  // checksum redone. Layout after the truncation: count 2 | 10 "max_weight" | 1 "0" | 12
  // "sdf_distance" | 10 "projective".
  auto rewritten = [&](size_t at, const std::string& bytes) {
    std::string s = good.substr(0, good.size() - 8);
    s.replace(at, bytes.size(), bytes);
    const uint64_t h = fnv1a(s.data(), s.size());
    s.append(reinterpret_cast<const char*>(&h), sizeof h);
    return s;
  };
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), sizeof v); };
  const size_t count_at = key_length_at - 4, value_length_at = key_length_at + 4 + 10;
  ASSERT_EQ(good.substr(key_length_at + 4, 10), "max_weight");  // the offsets are the layout's
  expect_refused(rewritten(count_at, u32(65)), "implausible parameter count");
  expect_refused(rewritten(value_length_at, u32(257)), "implausible parameter value length");
}

TEST(VolumeFile, AKeyListedTwiceIsRefused) {
  SparseGrid<TsdfVoxel> grid(GridConfig{1.0, 4});
  grid.allocate_block({0, 0, 0});
  test::TempDir dir;
  // Two keys of the same length, then the second renamed to the first (checksum redone).
  save_volume(dir / "v.bfv", grid, "tsdf", 3.0, {{"aa", "1"}, {"bb", "2"}});
  std::string s = read_all(dir / "v.bfv");
  s.resize(s.size() - 8);
  const size_t bb = s.find("bb");
  ASSERT_NE(bb, std::string::npos);
  s.replace(bb, 2, "aa");
  const uint64_t h = fnv1a(s.data(), s.size());
  s.append(reinterpret_cast<const char*>(&h), sizeof h);
  write_all(dir / "twice.bfv", s);
  VolumeHeader header;
  try {
    load_volume<TsdfVoxel>(dir / "twice.bfv", header);
    ADD_FAILURE() << "accepted a key listed twice";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a volume parameter is listed twice"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_volume<TsdfVoxel>(dir / "missing.bfv", header), Error);
}

}  // namespace
}  // namespace binfuse::fusion
