// Piles of parts in the bin by rigid-body physics (SPEC §11 "Scene"): Bullet, parts collide as
// compounds of convex hulls (their convex pieces), the bin as static boxes; parts are dropped
// with random orientations and simulated until at rest. "full" bins stack many parts (severe
// occlusion), "low" bins drop a few parts at separated places. Deterministic for a seed:
// single-threaded Bullet, fixed time step, no wall-clock dependence.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "binfuse/sim/scene.h"

namespace binfuse::sim {

struct PileConfig {
  std::string bin = "full";     // full | low
  int num_parts = 0;            // 0 = the part's full_bin_count / low_bin_count
  uint64_t seed = 0;
  double time_step_s = 1.0 / 300.0;  // fixed physics step (CCD guards thin parts)
  double max_time_s = 15.0;          // simulated time limit
  double rest_motion_mm = 0.5;       // at rest: over rest_hold_s no part moved more than this ...
  double rest_turn_deg = 2.0;        // ... nor turned more than this
  double rest_hold_s = 0.5;
  double friction = 0.6;
  double restitution = 0.05;
  double density_g_cm3 = 7.8;        // steel; only ratios matter (one kind of part per bin)
  void validate() const;
};

struct PileResult {
  std::vector<SceneObject> objects;  // parts that ended inside the bin
  int dropped = 0;                   // parts dropped
  bool at_rest = false;              // false when max_time_s ran out first
  double simulated_s = 0.0;
  // Largest motion of any part over the last rest_hold_s window (what the rest test compares),
  // and which part it was (index into the dropped parts).
  double last_motion_mm = 0.0;
  double last_turn_deg = 0.0;
  int slowest_part = -1;
};

// The most parts one bin may be given (PileConfig::num_parts, SimulationConfig::num_parts):
// kMaxBinLoadFactor times the part's full_bin_count, the stacked heap of a full bin (which covers
// the bin floor about 1.4 times; parts.cpp). A generous bound: more parts pile up above the rim,
// fall out, and only lengthen the physics (docs/reliability.md, F11: 100000 parts ran on and on).
inline constexpr int kMaxBinLoadFactor = 4;
int max_num_parts(const PartModel& part);
// Throws binfuse::Error naming "num_parts" (and the part, its default counts and the maximum) when
// num_parts > max_num_parts(part). num_parts <= 0 (the default) is not checked here.
void check_num_parts(int num_parts, const PartModel& part);

// Drops parts of `part_index` (into scene.parts) into scene.bin; scene.objects is not changed.
// Throws binfuse::Error for a bad config, and for more parts than max_num_parts (check_num_parts).
PileResult drop_pile(const SimScene& scene, int part_index, const PileConfig& config);

}  // namespace binfuse::sim
