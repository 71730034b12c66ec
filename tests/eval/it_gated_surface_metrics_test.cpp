// One meshing and one evaluation for many PSDF surface gates (issue 13's train sweep) against the
// brute force it replaces: for every gate, set the gate, mesh the volume and evaluate the mesh.
#include "binfuse/eval/gated_surface_metrics.h"

#include <gtest/gtest.h>

#include <numeric>

#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/sim/generator.h"
#include "test_support.h"

namespace binfuse::eval {
namespace {

TEST(GatedSurfaceMetrics, EveryGateEqualsMeshingAndEvaluatingThatGate) {
  test::TempDir dir;
  sim::SimulationConfig sc;
  sc.out_dir = dir.path();
  sc.object = "Gear";
  sc.bin = "full";
  sc.views = 4;
  sc.scale = 0.25;
  sc.seed = 33;
  const auto summary = sim::simulate(sc);
  const io::RobiScene scene = io::read_robi_scene(summary.front().scene_dir);
  std::vector<size_t> views(scene.views.size());
  std::iota(views.begin(), views.end(), size_t{0});
  TruthConfig tc;
  tc.sample_spacing_mm = 0.75;
  const TruthSurface truth = load_truth(scene, views, tc);

  const auto sequence = io::make_depth_sequence(scene);
  fusion::SceneFusionInputs in;
  in.sequence = sequence.get();
  in.robi = &scene;
  fusion::MethodConfig c;
  c.method = fusion::FusionMethod::Psdf;
  c.grid.voxel_size_mm = 1.5;
  c.integration.truncation_mm = 4.5;
  auto f = fusion::make_scene_fusion(c, in);
  for (size_t v : views) f->integrate(v);

  // A grid like the sweep's, and one gate looser than all of it.
  std::vector<fusion::SurfaceGate> gates;
  for (double s : {0.75, 1.0, 2.0})
    for (double p : {0.3, 0.5, 0.7}) gates.push_back({s, p});
  gates.push_back({3.0, 0.2});
  const fusion::GatedMesh gated = f->extract_gated_mesh(gates);
  ASSERT_EQ(gated.vertex_gates.size(), gated.mesh.vertices.size());
  const std::vector<SurfaceMetrics> all = evaluate_gated_surface(gated, truth, {}, "gated");
  ASSERT_EQ(all.size(), gates.size());

  size_t distinct = 0, previous = 0;
  for (size_t g = 0; g < gates.size(); ++g) {
    SCOPED_TRACE("gate sigma " + std::to_string(gates[g].sigma_threshold_mm) + " pi " +
                 std::to_string(gates[g].inlier_threshold));
    f->set_surface_gate(gates[g].sigma_threshold_mm, gates[g].inlier_threshold);
    const Mesh mesh = f->extract_mesh();
    const std::vector<uint32_t> kept = gated.vertices_of(g);
    ASSERT_EQ(kept.size(), mesh.vertices.size());
    for (size_t i = 0; i < kept.size(); ++i) ASSERT_EQ(gated.mesh.vertices[kept[i]], mesh.vertices[i]) << i;
    distinct += mesh.vertices.size() != previous ? 1u : 0u;
    previous = mesh.vertices.size();
    if (mesh.empty()) {
      EXPECT_EQ(all[g].reconstructed_vertices, 0u);
      EXPECT_TRUE(std::isnan(all[g].mean_distance_mm));
      continue;
    }
    const SurfaceMetrics one = evaluate_surface(mesh, truth, {}, "one gate");
    EXPECT_EQ(all[g].reconstructed_vertices, one.reconstructed_vertices);
    EXPECT_EQ(all[g].evaluated_vertices, one.evaluated_vertices);
    EXPECT_EQ(all[g].bin_vertices, one.bin_vertices);
    EXPECT_EQ(all[g].inliers, one.inliers);
    EXPECT_EQ(all[g].outliers, one.outliers);
    EXPECT_EQ(all[g].truth_samples, one.truth_samples);
    EXPECT_EQ(all[g].truth_samples_reached, one.truth_samples_reached);
    EXPECT_NEAR(all[g].mean_distance_mm, one.mean_distance_mm, 1e-9);
    EXPECT_DOUBLE_EQ(all[g].completeness_pct, one.completeness_pct);
  }
  // The gates must matter on this scene, or the test proves nothing.
  EXPECT_GE(distinct, 6u);
}

}  // namespace
}  // namespace binfuse::eval
