// The inlier model that ships with binfuse (SPEC §4): trained with `binfuse train-inlier-model`
// on the simulator's training split (provenance in "trained_on"; docs/confidence.md). Retrain
// with the same command on other data and pass --model to use that instead.
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::stereo {
namespace {

constexpr const char* kDefaultModelJson = R"json({
  "bins": 32,
  "confidence_range": [
    0.0,
    1.0
  ],
  "format": "binfuse.inlier_model",
  "labelling": {
    "rule": "inlier when |shift(Z) - shift(Z_gt)| <= threshold_px",
    "threshold_px": 1.0
  },
  "p_confidence_given_inlier": [
    0.018569522412819003,
    0.007557489571938598,
    0.006393393357294835,
    0.005917969923908209,
    0.005681760809722439,
    0.005557104905696666,
    0.0055483297070526155,
    0.005662287081224681,
    0.0057757636225943335,
    0.0059748284027936385,
    0.006362620057940352,
    0.0068323937058986164,
    0.007664474870475664,
    0.008392696149731335,
    0.007653415716020147,
    0.006505307192056642,
    0.007031698902499129,
    0.007846950918991694,
    0.008935556383656493,
    0.010268424911947493,
    0.011938958275733571,
    0.01434300207960187,
    0.017476228828330668,
    0.02210292226135667,
    0.028849006479222013,
    0.039187993604923727,
    0.055011720299558836,
    0.08054093690271551,
    0.12015254420656578,
    0.1688592241762733,
    0.1968799961533376,
    0.0945254781281179
  ],
  "p_confidence_given_outlier": [
    0.49406523786689077,
    0.06799633245914237,
    0.041044280713702204,
    0.03021347649446823,
    0.024160784491363003,
    0.020401086516788996,
    0.018381439869043174,
    0.016143115316669034,
    0.01447960125646076,
    0.01381575761741051,
    0.013217517349748754,
    0.012017912844359125,
    0.011666466211920757,
    0.010893283620556348,
    0.01080893642877114,
    0.010501225377258436,
    0.010448117886134416,
    0.01064805197036602,
    0.011140077255779736,
    0.011357193175374994,
    0.011992921083830176,
    0.012283450299979225,
    0.012798905360888832,
    0.013315922406831498,
    0.013661121099137629,
    0.014323402753154819,
    0.014798246203204881,
    0.014874783469824793,
    0.014087543013162849,
    0.01280202933095495,
    0.008611223487256545,
    0.003050556769565034
  ],
  "prior_inlier": 0.9285438507019775,
  "smoothing_count": 1.0,
  "trained_on": "binfuse simulate training split: the 7 procedural ROBI-like parts (Zigzag, Chrome_screw, Gear, Eye_bolt, Tube_fitting, DIN_connector, DSub_connector), one full bin each (--bin full --views 6 --scale 0.5, seeds 101..107), 42 views; raw depth (simulated SGBM) vs Sim/Exact_Depth; confidence: window 7 px, MLM sigma 0.2, shift margin 16 px; binfuse commit c74b925 (stereo) with the simulator of commit 814898c",
  "training_pixels": {
    "inliers": 8318868,
    "outliers": 640179
  },
  "version": 1
})json";

}  // namespace

InlierModel InlierModel::builtin_default() {
  return from_json(kDefaultModelJson, "built-in inlier model (default_inlier_model.cpp)");
}

}  // namespace binfuse::stereo
