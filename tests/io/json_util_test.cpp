#include "binfuse/io/json_util.h"

#include <gtest/gtest.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

Pose awkward_pose() {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(1.234567, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(0.1 + 0.2, -123.456789012345, 4.5e2 / 3.0);
  return p;
}

TEST(JsonUtil, PoseRoundTripIsBitExact) {
  test::TempDir tmp;
  const Pose p = awkward_pose();
  nlohmann::json j;
  j["cam_pose"] = pose_to_json(p);
  write_json_file(tmp / "pose.json", j);
  const nlohmann::json back = read_json_file(tmp / "pose.json");
  const Pose q = pose_from_json(back["cam_pose"], "test");
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(p.matrix()(r, c), q.matrix()(r, c)) << r << "," << c;
}

TEST(JsonUtil, RowMajorOrderAndNestedForm) {
  // Translation is in entries 3, 7, 11 of the row-major list.
  const nlohmann::json flat = nlohmann::json::parse(
      "[0,-1,0,10, 1,0,0,20, 0,0,1,30, 0,0,0,1]");
  const Pose p = pose_from_json(flat, "test");
  EXPECT_EQ(p.translation(), Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ((p * Eigen::Vector3d(1, 0, 0)), Eigen::Vector3d(10, 21, 30));  // x -> +y (90 deg about z)
  const nlohmann::json nested = nlohmann::json::parse(
      "[[0,-1,0,10],[1,0,0,20],[0,0,1,30],[0,0,0,1]]");
  EXPECT_EQ(pose_from_json(nested, "test").matrix(), p.matrix());
}

TEST(JsonUtil, SlightlyNonOrthonormalIsCleanedUp) {
  // 6 printed digits, as text files often have: accepted and re-orthonormalised.
  const nlohmann::json j = nlohmann::json::parse(
      "[0.955336,-0.29552,0,0, 0.29552,0.955336,0,0, 0,0,1,0, 0,0,0,1]");
  const Pose p = pose_from_json(j, "test");
  const Eigen::Matrix3d r = p.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

TEST(JsonUtil, BadPosesAreErrorsNamingWhere) {
  const auto expect_error = [](const std::string& text) {
    try {
      pose_from_json(nlohmann::json::parse(text), "scene/DEPTH_view_3.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("DEPTH_view_3.json"), std::string::npos) << e.what();
    }
  };
  expect_error("[1,0,0,0, 0,1,0,0, 0,0,1,0]");                // 12 numbers
  expect_error("[2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]");       // scale: not rigid
  expect_error("[1,0,0,0, 0,1,0,0, 0,0,-1,0, 0,0,0,1]");      // reflection
  expect_error("[1,0,0,\"a\", 0,1,0,0, 0,0,1,0, 0,0,0,1]");   // not a number
  expect_error("{\"a\": 1}");                                   // not an array
}

TEST(JsonUtil, InvalidJsonFileNamesTheFile) {
  test::TempDir tmp;
  std::ofstream(tmp / "bad.json") << "{\"cam_pose\": [1, 2,";
  try {
    read_json_file(tmp / "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  EXPECT_THROW(read_json_file(tmp / "missing.json"), Error);
}

}  // namespace
}  // namespace binfuse::io
