// stereo::scene_confidence on the shared ROBI sample against the pipeline assembled by hand: per
// view compute_confidence of the pattern pair and raw depth and evaluate_confidence_maps against the
// sprayed truth; the pooled evaluation equals the evaluation of the views' maps stacked by hand.
#include "binfuse/stereo/scene_confidence.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace binfuse::stereo {
namespace {

TEST(SceneConfidence, EqualsThePipelineAssembledByHand) {
  BINFUSE_REQUIRE_SHARED_DATA("robi-sample/Zigzag/Scene_1");
  const io::RobiScene scene = io::read_robi_scene(test::shared_data() / "robi-sample/Zigzag/Scene_1");
  SceneConfidenceConfig config;
  config.truth = TruthDepth::sprayed;
  size_t calls = 0;
  const SceneConfidence r = scene_confidence(scene, config, [&](const ViewConfidence& v, const ConfidenceMaps& maps) {
    EXPECT_EQ(v.pixels, maps.pixels_with_shift);
    ++calls;
  });
  ASSERT_EQ(r.views.size(), scene.views.size());
  EXPECT_EQ(calls, scene.views.size());
  std::vector<cv::Mat> c, m, n, lr, s, t;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    const auto [left, right] = scene.load_pattern_pair(v);
    const FloatImage shifts = shifts_from_depth(scene.load_depth(v), scene.rig);
    const FloatImage truth = shifts_from_depth(scene.load_gt_depth(v), scene.rig);
    ConfidenceConfig cc;
    cc.left_right_baseline = true;
    const ShiftRange range = shift_range_of(shifts, cc.shift_margin_px);
    const auto maps = compute_confidence(left, right, shifts, range, cc);
    const auto e = evaluate_confidence_maps(maps, shifts, truth, {});
    EXPECT_EQ(r.views[v].name, scene.views[v].name);
    EXPECT_EQ(r.views[v].range.min_shift, range.min_shift);
    EXPECT_EQ(r.views[v].range.max_shift, range.max_shift);
    ASSERT_TRUE(r.views[v].evaluation.has_value());
    EXPECT_EQ(r.views[v].evaluation->to_json(), e.to_json());
    c.push_back(maps.confidence), m.push_back(maps.mlm), n.push_back(maps.ncc), lr.push_back(maps.left_right);
    s.push_back(shifts), t.push_back(truth);
  }
  ConfidenceMaps all;
  cv::vconcat(c, all.confidence), cv::vconcat(m, all.mlm), cv::vconcat(n, all.ncc), cv::vconcat(lr, all.left_right);
  cv::Mat shifts, truth;
  cv::vconcat(s, shifts), cv::vconcat(t, truth);
  ASSERT_TRUE(r.pooled.has_value());
  EXPECT_EQ(r.pooled->to_json(), evaluate_confidence_maps(all, shifts, truth, {}).to_json());
  EXPECT_TRUE(r.materials.empty());  // real data: no material map
  const auto j = nlohmann::json::parse(to_json(r, config));
  EXPECT_EQ(j["truth"], "sprayed");
  EXPECT_EQ(j["views"].size(), scene.views.size());
  EXPECT_EQ(j["pooled"]["all"]["pixels"], r.pooled->pixels);
  EXPECT_EQ(summary(*r.pooled).substr(0, std::to_string(r.pooled->pixels).size() + 7),
            std::to_string(r.pooled->pixels) + " pixels");
}

}  // namespace
}  // namespace binfuse::stereo
