// realdata: the observation cache on the ROBI fixture (a layout binfuse did not write): a second
// request is served from disk bit-identically, damaged entries are rebuilt, other settings get
// other entries.
#include <gtest/gtest.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "binfuse/fusion/observation_cache.h"
#include "test_support.h"

namespace binfuse::fusion {
namespace {

bool same(const FloatImage& a, const FloatImage& b) {
  if (a.size() != b.size()) return false;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      const float x = a(v, u), y = b(v, u);
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
    }
  return true;
}

TEST(RealdataObservationCache, ServesRepeatedViewsFromDisk) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample/Zigzag/Scene_1");
  const io::RobiScene scene = io::read_robi_scene(test::shared_data() / "robi-sample/Zigzag/Scene_1");
  const stereo::InlierModel model = stereo::InlierModel::builtin_default();
  test::TempDir dir;
  ObservationCache cache(dir / "cache");
  const Observation direct = build_observation(scene, 1, model);
  const Observation first = cache.get(scene, 1, model);
  EXPECT_EQ(cache.misses(), 1u);
  const auto entry = cache.entry_path(scene, 1, model, {});
  ASSERT_TRUE(std::filesystem::exists(entry));
  const Observation second = cache.get(scene, 1, model);
  EXPECT_EQ(cache.hits(), 1u);
  for (const Observation* o : {&first, &second}) {
    EXPECT_TRUE(same(o->sigma_mm, direct.sigma_mm));
    EXPECT_TRUE(same(o->inlier_probability, direct.inlier_probability));
    EXPECT_TRUE(same(o->confidence, direct.confidence));
    EXPECT_EQ(o->T_world_camera.matrix(), direct.T_world_camera.matrix());
  }
  // A damaged entry is computed again, not trusted.
  {
    std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');
  }
  const Observation third = cache.get(scene, 1, model);
  EXPECT_EQ(cache.misses(), 2u);
  EXPECT_TRUE(same(third.sigma_mm, direct.sigma_mm));
  // Other settings, other entry.
  ObservationConfig other;
  other.confidence.window_size_px = 5;
  EXPECT_NE(cache.entry_path(scene, 1, model, other), entry);
  // A folder below a file cannot be created.
  EXPECT_THROW(ObservationCache{dir / "cache" / entry.filename() / "sub"}, binfuse::Error);
}

}  // namespace
}  // namespace binfuse::fusion
