#include "binfuse/io/frame_manifest.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

// A 4x3 16-bit depth image in mm with a 65535 "no depth" marker, as Kinect data has.
void write_raw_depth(const fs::path& path) {
  cv::Mat_<uint16_t> raw(3, 4, uint16_t{1000});
  raw(0, 0) = 0;
  raw(0, 1) = 65535;
  raw(0, 2) = 150;   // below depth_min_mm
  raw(0, 3) = 7000;  // above depth_max_mm
  raw(2, 3) = 1234;
  ASSERT_TRUE(cv::imwrite(path.string(), raw));
}

nlohmann::json base_manifest() {
  return nlohmann::json::parse(R"({
    "format": "binfuse-frame-manifest", "version": 1, "description": "unit test",
    "camera": {"width": 4, "height": 3, "fx": 585, "fy": 586, "cx": 1.5, "cy": 1.0},
    "depth_scale_mm_per_unit": 1.0, "depth_min_mm": 200, "depth_max_mm": 6000,
    "invalid_raw_values": [65535],
    "pose_convention": "T_camera_world", "pose_unit": "m",
    "frames": [
      {"name": "a", "depth": "d0.png", "pose": "p0.txt"},
      {"depth": "sub/d1.png", "pose": [1,0,0,0.5, 0,1,0,0, 0,0,1,0, 0,0,0,1]}
    ]})");
}

class FrameManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(tmp_ / "data/sub");
    write_raw_depth(tmp_ / "data/d0.png");
    write_raw_depth(tmp_ / "data/sub/d1.png");
    // World-to-camera: rotation 90 deg about z, translation (1, 2, 3) m; 7-Scenes text layout.
    std::ofstream(tmp_ / "data/p0.txt") << " 0.0 -1.0 0.0 1.0\n 1.0 0.0 0.0 2.0\n"
                                           " 0.0 0.0 1.0 3.0\n 0.0 0.0 0.0 1.0\n";
  }
  fs::path write(const nlohmann::json& j, const std::string& name = "data/m.json") {
    std::ofstream(tmp_ / name) << j.dump(2);
    return tmp_ / name;
  }
  test::TempDir tmp_;
};

TEST_F(FrameManifestTest, ParsesAndConvertsToMillimetresAndTWorldCamera) {
  const FrameManifest m = read_frame_manifest(write(base_manifest()));
  EXPECT_EQ(m.description, "unit test");
  EXPECT_EQ(m.camera.width, 4);
  EXPECT_EQ(m.camera.fy, 586.0);
  EXPECT_EQ(m.camera.cx, 1.5);
  ASSERT_EQ(m.frames.size(), 2u);
  EXPECT_EQ(m.frames[0].name, "a");
  EXPECT_EQ(m.frames[1].name, "d1");  // default: the depth file's stem
  EXPECT_EQ(m.data_root, fs::weakly_canonical(tmp_ / "data"));

  // T_camera_world = [Rz(90) | (1,2,3) m]; T_world_camera = inverse, in mm:
  // R^T = Rz(-90), t = -R^T (1000, 2000, 3000) = -(2000, -1000, 3000).
  const Pose p = m.load_pose(0);
  EXPECT_NEAR((p.translation() - Eigen::Vector3d(-2000, 1000, -3000)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p.linear() * Eigen::Vector3d::UnitY() - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  const Pose q = m.load_pose(1);
  EXPECT_NEAR((q.translation() - Eigen::Vector3d(-500, 0, 0)).norm(), 0.0, 1e-12);

  const DepthImage d = m.load_depth(0);
  EXPECT_EQ(d(0, 0), 0.0f);     // 0
  EXPECT_EQ(d(0, 1), 0.0f);     // 65535 marker (also above max)
  EXPECT_EQ(d(0, 2), 0.0f);     // below min
  EXPECT_EQ(d(0, 3), 0.0f);     // above max
  EXPECT_EQ(d(1, 1), 1000.0f);
  EXPECT_EQ(d(2, 3), 1234.0f);
}

TEST_F(FrameManifestTest, DataRootDefaultsToManifestFolderOrRootKeyOrOption) {
  // Manifest elsewhere with "root" relative to its own folder.
  nlohmann::json j = base_manifest();
  fs::create_directories(tmp_ / "manifests");
  j["root"] = "../data";
  EXPECT_EQ(read_frame_manifest(write(j, "manifests/m.json")).frames.size(), 2u);
  // Without "root" the frames are not found next to the manifest ...
  j.erase("root");
  const fs::path elsewhere = write(j, "manifests/m2.json");
  EXPECT_THROW(read_frame_manifest(elsewhere), Error);
  // ... unless a data root is given (the command line's --data-root).
  ManifestReadOptions options;
  options.data_root = tmp_ / "data";
  const FrameManifest m = read_frame_manifest(elsewhere, options);
  EXPECT_EQ(m.load_depth(1)(2, 3), 1234.0f);
  options.data_root = tmp_ / "no_such_folder";
  EXPECT_THROW(read_frame_manifest(elsewhere, options), Error);
}

TEST_F(FrameManifestTest, MillimetreWorldToCameraPosesAreKept) {
  nlohmann::json j = base_manifest();
  j["pose_convention"] = "T_world_camera";
  j["pose_unit"] = "mm";
  const FrameManifest m = read_frame_manifest(write(j));
  EXPECT_NEAR((m.load_pose(0).translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-12);
}

TEST_F(FrameManifestTest, BadManifestsAreErrorsNamingTheProblem) {
  const auto expect_error = [&](nlohmann::json j, const std::string& mention) {
    try {
      const FrameManifest m = read_frame_manifest(write(j, "data/bad.json"));
      for (size_t i = 0; i < m.frames.size(); ++i) {
        m.load_depth(i);
        m.load_pose(i);
      }
      ADD_FAILURE() << "no error, expected " << mention;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = base_manifest();
  j.erase("camera");
  expect_error(j, "camera");
  j = base_manifest();
  j["camera"]["width"] = 5;  // images are 4 wide
  expect_error(j, "d0.png");
  j = base_manifest();
  j["pose_convention"] = "camera_to_world";
  expect_error(j, "pose_convention");
  j = base_manifest();
  j["pose_unit"] = "cm";
  expect_error(j, "pose_unit");
  j = base_manifest();
  j["frames"][0]["depth"] = "missing.png";
  expect_error(j, "missing.png");
  j = base_manifest();
  j["frames"][0]["pose"] = "missing.txt";
  expect_error(j, "missing.txt");
  j = base_manifest();
  j["frames"][1]["pose"] = {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  expect_error(j, "frames[1]");
  j = base_manifest();
  j["frames"] = nlohmann::json::array();
  expect_error(j, "no frames");
  j = base_manifest();
  j["depth_scale_mm_per_unit"] = -1;
  expect_error(j, "depth_scale_mm_per_unit");
  j = base_manifest();
  j["format"] = "something-else";
  expect_error(j, "format");
  // Pose text files with too few numbers / not rigid / garbage.
  std::ofstream(tmp_ / "data/p0.txt") << "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0";
  expect_error(base_manifest(), "p0.txt");
  std::ofstream(tmp_ / "data/p0.txt") << "1 0 0 0 0 1 0 0 0 0 3 0 0 0 0 1";
  expect_error(base_manifest(), "p0.txt");
  std::ofstream(tmp_ / "data/p0.txt") << "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 x1";
  expect_error(base_manifest(), "p0.txt");
  std::ofstream(tmp_ / "data/bad.json") << "{ not json";
  EXPECT_THROW(read_frame_manifest(tmp_ / "data/bad.json"), Error);
}

// F11 (docs/reliability.md): two frames of one name would be chosen and reported as one view, so
// the manifest is refused naming itself, the name and both frame indices.
TEST_F(FrameManifestTest, TwoFramesWithOneNameAreRefusedNamingBoth) {
  const auto problem_of = [&](const nlohmann::json& j) {
    try {
      read_frame_manifest(write(j, "data/dup.json"));
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), (tmp_ / "data/dup.json").string());
      EXPECT_NE(e.fix().find("give each frame its own \"name\""), std::string::npos) << e.what();
      return e.problem();
    }
    return std::string("accepted");
  };
  nlohmann::json j = base_manifest();
  j["frames"][1]["name"] = "a";  // frames[0] is "a"
  EXPECT_EQ(problem_of(j), "frames[0] and frames[1] have the same name 'a'");
  // A frame without a name is named after its depth file's stem: "d1" twice.
  j = base_manifest();
  j["frames"][0]["name"] = "d1";
  EXPECT_EQ(problem_of(j), "frames[0] and frames[1] have the same name 'd1' (frames[1] is named after its depth file)");
  // The same depth file twice, both unnamed.
  j = base_manifest();
  j["frames"].push_back(j["frames"][1]);
  EXPECT_EQ(problem_of(j), "frames[1] and frames[2] have the same name 'd1' (frames[2] is named after its depth file)");
  // Distinct names stay accepted, even for one depth file.
  j["frames"][2]["name"] = "d1-again";
  EXPECT_EQ(problem_of(j), "accepted");
}

TEST_F(FrameManifestTest, RotationToleranceIsAParameter) {
  // A rotation scaled by 1.0002 (|R^T R - I| = 4e-4, like 7-Scenes' slightly off poses).
  std::ofstream(tmp_ / "data/p0.txt") << "1.0002 0 0 0  0 1.0002 0 0  0 0 1.0002 0  0 0 0 1";
  nlohmann::json j = base_manifest();
  EXPECT_THROW(read_frame_manifest(write(j)).load_pose(0), Error);
  j["pose_rotation_tolerance"] = 1e-3;
  const Pose p = read_frame_manifest(write(j)).load_pose(0);
  // Accepted and re-orthonormalised.
  EXPECT_NEAR((p.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  // A clearly non-rigid pose stays an error.
  j["frames"][1]["pose"] = {1.5, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_THROW(read_frame_manifest(write(j)), Error);
  j["pose_rotation_tolerance"] = 0.5;
  EXPECT_THROW(read_frame_manifest(write(j)), Error);
}

TEST(PoseTextFile, ReadsSixteenNumbersInRowMajorOrder) {
  test::TempDir tmp;
  std::ofstream(tmp / "p.txt") << "  7.0352107e-001\t  3.1905547e-001\t -6.3492483e-001\t -9.1287065e-001\t\n"
                                  "1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  const auto v = read_pose_text_file(tmp / "p.txt");
  EXPECT_EQ(v[0], 0.70352107);
  EXPECT_EQ(v[3], -0.91287065);
  EXPECT_EQ(v[15], 12.0);
  std::ofstream(tmp / "long.txt") << "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 5";
  EXPECT_THROW(read_pose_text_file(tmp / "long.txt"), Error);
}

}  // namespace
}  // namespace binfuse::io
