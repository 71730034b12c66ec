// SceneFusion::prefetch (TSDF): the depth frames read ahead in the background while a view is
// integrated give the same volume and mesh as reading each frame when it is integrated, on any
// thread count and for hints in another order than the views come; a frame that fails to load
// fails its own integrate(), after the views before it, as without hints.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "binfuse/core/analytic_scene.h"
#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/fusion/fuse_views.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/io/depth_sequence.h"

namespace binfuse::fusion {
namespace {

const Camera kCamera{300.0, 300.0, 99.5, 79.5, 200, 160, 1.0};

// Renders an analytic bin from dome poses; load(failing) throws; counts the loads.
class RenderedSequence final : public io::DepthSequence {
 public:
  explicit RenderedSequence(size_t failing = ~size_t{0})
      : scene_(AnalyticScene::demo_bin()), poses_(dome_poses(6, {0, 0, 0}, 450.0, 50.0)), failing_(failing) {}
  size_t size() const override { return poses_.size(); }
  const Camera& camera() const override { return kCamera; }
  io::DepthFrame load(size_t i) const override {
    ++loads;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      loader_threads.insert(std::this_thread::get_id());
    }
    require(i != failing_, "frame " + std::to_string(i) + " is unreadable", "test sequence", "");
    return {"view_" + std::to_string(i), scene_.render_depth(kCamera, poses_[i], {0.3, 7 + static_cast<unsigned long long>(i)}), poses_[i]};
  }
  std::string description() const override { return "rendered test bin"; }
  mutable std::atomic<int> loads{0};
  mutable std::set<std::thread::id> loader_threads;  // the threads load() ran on

 private:
  AnalyticScene scene_;
  std::vector<Pose> poses_;
  size_t failing_;
  mutable std::mutex mutex_;
};

MethodConfig tsdf_config() {
  MethodConfig c;
  c.method = FusionMethod::Tsdf;
  c.grid.voxel_size_mm = 2.0;
  c.integration.truncation_mm = 6.0;
  return c;
}

SceneFusionInputs inputs(const io::DepthSequence& sequence) {
  SceneFusionInputs in;
  in.sequence = &sequence;
  return in;
}

// The mesh of views fused one integrate() at a time, no hints.
Mesh fused_without_hints(const std::vector<size_t>& views) {
  RenderedSequence sequence;
  const auto f = make_scene_fusion(tsdf_config(), inputs(sequence));
  for (size_t v : views) f->integrate(v);
  return f->extract_mesh();
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  ASSERT_GT(a.num_vertices(), 100u);
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_triangles(), b.num_triangles());
  for (size_t i = 0; i < a.num_vertices(); ++i) ASSERT_EQ(a.vertices[i], b.vertices[i]) << i;
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(ScenePrefetch, ReadingAheadGivesTheSameMeshOnAnyThreadCount) {
  const std::vector<size_t> views = {5, 0, 3, 1, 4, 2};
  const Mesh reference = fused_without_hints(views);
  for (const int threads : {1, 2, 0}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    ThreadLimit limit(threads);
    RenderedSequence sequence;
    const auto f = make_scene_fusion(tsdf_config(), inputs(sequence));
    const FuseViewsSummary s = fuse_views(*f, views);
    EXPECT_EQ(s.names, (std::vector<std::string>{"view_5", "view_0", "view_3", "view_1", "view_4", "view_2"}));
    expect_same_mesh(f->extract_mesh(), reference);
    EXPECT_EQ(sequence.loads, 6) << "every frame read once";
    // Read ahead on a thread of its own, or (one thread) by the integrating thread alone.
    const bool ahead = allowed_threads() >= 2;
    EXPECT_EQ(sequence.loader_threads.count(std::this_thread::get_id()), ahead ? 0u : 1u);
    if (!ahead) {
      EXPECT_EQ(sequence.loader_threads.size(), 1u);
    }
  }
}

TEST(ScenePrefetch, HintsInAnotherOrderAreReadAgainNotMisused) {
  RenderedSequence sequence;
  const auto f = make_scene_fusion(tsdf_config(), inputs(sequence));
  f->prefetch(4);
  f->prefetch(2);
  f->integrate(2);  // not the first hint: read as without hints
  f->prefetch(1);
  f->prefetch(3);
  f->prefetch(5);   // a third hint drops the oldest (1)
  f->integrate(3);
  f->integrate(1);
  expect_same_mesh(f->extract_mesh(), fused_without_hints({2, 3, 1}));
  // Read: 4 and 2 ahead, 2 again, 1 / 3 / 5 ahead, 1 again (its hint was dropped); no hints at all
  // on one thread, so each frame once.
  EXPECT_EQ(sequence.loads, allowed_threads() >= 2 ? 7 : 3);
}

TEST(ScenePrefetch, AFrameThatFailsToLoadFailsItsOwnIntegrate) {
  RenderedSequence sequence(/*failing=*/3);
  const auto f = make_scene_fusion(tsdf_config(), inputs(sequence));
  std::vector<std::string> done;
  FuseViewsOptions o;
  o.progress = [&](size_t, size_t, const std::string& name) { done.push_back(name); };
  try {
    fuse_views(*f, {0, 1, 2, 3, 4, 5}, o);
    ADD_FAILURE() << "the unreadable frame was not reported";
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "frame 3 is unreadable");
  }
  EXPECT_EQ(done, (std::vector<std::string>{"view_0", "view_1", "view_2"}));
  expect_same_mesh(f->extract_mesh(), fused_without_hints({0, 1, 2}));
}

}  // namespace
}  // namespace binfuse::fusion
