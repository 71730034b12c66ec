// Peer check of the evaluation's exact closest-point distances: binfuse (Embree point query with
// its own point-triangle distance) against Open3D's RaycastingScene::ComputeDistance on a real
// industrial CAD model (T-LESS obj_05) with query points around and inside it.
#include <gtest/gtest.h>

#include <random>

#include "binfuse/eval/closest_point.h"
#include "binfuse/io/cad_import.h"
#include "open3d_distance.h"
#include "test_support.h"

namespace binfuse {
namespace {

TEST(EvalClosestPointPeer, DistancesEqualOpen3dsOnATlessModel) {
  BINFUSE_REQUIRE_SHARED_DATA("cad/tless/obj_05.stl");
  const Mesh model = io::import_cad(test::shared_data() / "cad/tless/obj_05.stl");
  Eigen::AlignedBox3f box;
  for (const auto& v : model.vertices) box.extend(v);
  std::mt19937 rng(11);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) {
      std::uniform_real_distribution<float> u(box.min()[k] - 20.0f, box.max()[k] + 20.0f);
      p[k] = u(rng);
    }
    points.push_back(p);
  }
  // Points on the surface too (vertices), where both must give ~0.
  for (size_t i = 0; i < model.vertices.size(); i += 7) points.push_back(model.vertices[i]);
  const std::vector<float> peer = peers::open3d_point_to_mesh_distance(model, points);
  const eval::ClosestPointSurface surface(model, std::vector<int32_t>(model.triangles.size(), 1));
  ASSERT_EQ(peer.size(), points.size());
  double max_diff = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const eval::ClosestPoint c = surface.closest(points[i]);
    ASSERT_TRUE(c.found);
    max_diff = std::max(max_diff, static_cast<double>(std::abs(c.distance - peer[i])));
  }
  // float arithmetic on coordinates of ~100 mm: agreement to a few micrometres.
  EXPECT_LT(max_diff, 5e-3) << "largest |binfuse - Open3D| distance difference, mm";
}

}  // namespace
}  // namespace binfuse
