// fusion/fuse_views: the view loop of `binfuse fuse` against a scripted SceneFusion whose views have
// hand-chosen valid-pixel counts and whose mesh records how many views it has seen, so the order of
// integration, the empty-view count and the moment of each snapshot can be checked exactly.
#include "binfuse/fusion/fuse_views.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::fusion {
namespace {

class ScriptedFusion : public SceneFusion {
 public:
  explicit ScriptedFusion(std::vector<size_t> valid_pixels) : SceneFusion(MethodConfig{}), valid_(std::move(valid_pixels)) {}
  std::pair<std::string, size_t> integrate(size_t view) override {
    require(view < valid_.size(), "no such view", "view", "");
    integrated.push_back(view);
    events.push_back("integrate " + std::to_string(view));
    return {"view_" + std::to_string(view), valid_[view]};
  }
  void prefetch(size_t view) override { events.push_back("prefetch " + std::to_string(view)); }
  std::pair<std::string, size_t> integrate(const Observation&) override { return {"obs", 0}; }
  // One vertex per view integrated so far.
  Mesh extract_mesh() const override {
    Mesh m;
    m.vertices.assign(integrated.size(), Eigen::Vector3f::Zero());
    return m;
  }
  void set_surface_gate(double, double) override {}
  void set_weight_gate(double) override {}
  size_t num_blocks() const override { return 0; }
  size_t num_voxels() const override { return 0; }
  void save_volume(const std::filesystem::path&) const override {}
  BlockIndex block_index(size_t) const override { return {}; }
  void observed_sdf(size_t, std::span<float>) const override {}

  std::vector<size_t> integrated;
  std::vector<std::string> events;  // integrate and prefetch calls in order

 private:
  std::vector<size_t> valid_;
};

TEST(FuseViews, IntegratesTheViewsInOrderAndCountsTheEmptyOnes) {
  ScriptedFusion f({100, 0, 7, 0, 50});
  std::vector<std::tuple<size_t, size_t, std::string>> steps;
  FuseViewsOptions o;
  o.progress = [&](size_t done, size_t total, const std::string& name) { steps.emplace_back(done, total, name); };
  const FuseViewsSummary s = fuse_views(f, {4, 1, 3, 0}, o);
  EXPECT_EQ(f.integrated, (std::vector<size_t>{4, 1, 3, 0}));
  EXPECT_EQ(s.views, 4u);
  EXPECT_EQ(s.empty_views, 2u);         // views 1 and 3
  EXPECT_EQ(s.valid_pixels, 150u);      // 50 + 0 + 0 + 100
  EXPECT_EQ(s.names, (std::vector<std::string>{"view_4", "view_1", "view_3", "view_0"}));
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[0], std::make_tuple(size_t{1}, size_t{4}, std::string("view_4")));
  EXPECT_EQ(steps[3], std::make_tuple(size_t{4}, size_t{4}, std::string("view_0")));
  EXPECT_TRUE(s.snapshot_views.empty());
  // The next two views are hinted before each is integrated (SceneFusion::prefetch).
  EXPECT_EQ(f.events, (std::vector<std::string>{"prefetch 4", "prefetch 1", "integrate 4", "prefetch 3", "integrate 1",
                                                "prefetch 0", "integrate 3", "integrate 0"}));
}

TEST(FuseViews, SnapshotsAfterTheAskedCountsButNotAtZeroOrTheEnd) {
  ScriptedFusion f({1, 1, 1, 1, 1});
  std::vector<std::pair<size_t, size_t>> meshed;  // (count, vertices = views seen by the mesh)
  FuseViewsOptions o;
  o.snapshots = {3, 0, 1, 3, 5, 9};  // 0: none; 5 = all views: the final mesh; 9: beyond; 3 twice: once
  o.snapshot = [&](size_t count, const Mesh& m) { meshed.emplace_back(count, m.num_vertices()); };
  const FuseViewsSummary s = fuse_views(f, {0, 1, 2, 3, 4}, o);
  EXPECT_EQ(s.snapshot_views, (std::vector<size_t>{1, 3}));
  EXPECT_EQ(meshed, (std::vector<std::pair<size_t, size_t>>{{1, 1}, {3, 3}}));
}

TEST(FuseViews, NoViewsFuseNothingAndAFailingViewPassesItsError) {
  ScriptedFusion f({1, 1});
  const FuseViewsSummary s = fuse_views(f, {});
  EXPECT_EQ(s.views, 0u);
  EXPECT_TRUE(f.integrated.empty());
  EXPECT_THROW(fuse_views(f, {0, 7}), Error);
  EXPECT_EQ(f.integrated, (std::vector<size_t>{0}));
}

}  // namespace
}  // namespace binfuse::fusion
