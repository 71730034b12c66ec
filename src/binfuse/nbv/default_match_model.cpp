// The match model that ships with binfuse (nbv/match_model.h): learned with `binfuse
// train-match-model` on the benchmark's paper-scale train scenes (provenance in "trained_on";
// docs/nbv.md). Pass --match-model to use another.
#include "binfuse/nbv/match_model.h"

namespace binfuse::nbv {
namespace {

constexpr const char* kDefaultModelJson = R"json({"bin_deg":10.0,"good":[12696,18819,9003,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,6820,20791,33621,36045,13937,0,0,0,0,0,0,0,0,0,0,0,0,0,0,329,10768,28358,46754,49492,12870,0,0,0,0,0,0,0,0,0,0,0,0,0,0,657,10215,26621,52632,52545,11249,0,0,0,0,0,0,0,0,0,0,0,0,0,0,116,7438,20066,43641,37985,8284,0,0,0,0,0,0,0,0,0,0,0,0,0,0,58,5616,13803,30078,20575,2987,0,0,0,0,0,0,0,0,0,0,0,0,0,0,97,2617,6823,8653,3325,421,0,0,0,0,0,0,0,0,0,0,0,0,0,0,25,663,1099,1004,557,58,0,0,0,0,0,0,0,0,0,0,0,0,0,0,5,102,37,27,0],"good_tolerance_mm":1.0,"incidence_bins":9,"kind":"binfuse match model","smoothing_count":4.0,"specular_bins":18,"total":[14352,21006,9938,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,7640,23475,38044,41573,16181,0,0,0,0,0,0,0,0,0,0,0,0,0,0,360,12503,33005,55221,59289,16250,0,0,0,0,0,0,0,0,0,0,0,0,0,0,727,12792,32972,64557,65373,15169,0,0,0,0,0,0,0,0,0,0,0,0,0,0,202,10436,27396,58379,52365,12864,0,0,0,0,0,0,0,0,0,0,0,0,0,0,120,8763,21855,45362,35851,7423,0,0,0,0,0,0,0,0,0,0,0,0,0,0,170,5754,13937,22861,18558,4118,0,0,0,0,0,0,0,0,0,0,0,0,0,0,259,3421,6367,10176,5990,355,0,0,0,0,0,0,0,0,0,0,0,0,0,0,36,582,394,380,0],"trained_on":"binfuse train-match-model on the paper-scale train scenes simulated so far (seed 7000 + n, 1280x1024): 218 views of Zigzag/Scene_1, Zigzag/Scene_4, Chrome_screw/Scene_1 (the parts' pixels, every 4th pixel, every 1th view; 914801 points seen by all three eyes, good = raw depth within 1 mm of the exact depth)"})json";

}  // namespace

const MatchModel& MatchModel::built_in() {
  static const MatchModel model = from_json(nlohmann::json::parse(kDefaultModelJson), "built-in match model");
  return model;
}

}  // namespace binfuse::nbv
