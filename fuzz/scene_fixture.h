// A small simulated ROBI scene (one view, 0.25 scale) for the harnesses of the scene's JSON and
// list files: each run overwrites one file of it with the input, reads the scene the way the
// commands do, and puts the original back.
#pragma once

#include <fstream>
#include <iterator>
#include <map>

#include "binfuse/eval/detection.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/robi.h"
#include "binfuse/nbv/view_source.h"
#include "binfuse/sim/generator.h"
#include "fuzz_support.h"

namespace binfuse::fuzz {

inline const std::filesystem::path& fixture_scene() {
  static const std::filesystem::path dir = [] {
    sim::SimulationConfig c;
    c.out_dir = work_dir() / "data";
    c.object = "Gear";
    c.bin = "low";
    c.views = 1;
    c.scale = 0.25;
    c.seed = 3;
    c.overwrite = true;
    return sim::simulate(c).front().scene_dir;
  }();
  return dir;
}

inline std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Replaces `relative` (a file of the fixture) with the input for one run of fn, then restores it.
template <typename Fn>
int with_scene_file(const std::string& relative, const uint8_t* data, size_t size, Fn fn) {
  const std::filesystem::path path = fixture_scene() / relative;
  static std::map<std::string, std::string> original;
  if (!original.count(relative)) original[relative] = read_all(path);
  write_bytes(path, data, size);
  accept_errors(fn);
  const std::string& o = original[relative];
  write_bytes(path, reinterpret_cast<const uint8_t*>(o.data()), o.size());
  return 0;
}

// What the commands read of a scene: the views, poses and rig, the objects' poses, and the
// simulator's extras (Table 2's top-centre view, visibility, bin type, category, error metric,
// the bin's box).
inline void read_scene_like_the_commands() {
  const io::RobiScene scene = io::read_robi_scene(fixture_scene());
  const size_t view = eval::top_centre_view_index(scene);
  (void)eval::read_ground_truth_instances(scene, scene.views.at(view).name);
  (void)eval::error_kind_of(scene);
  (void)eval::bin_of(scene);
  (void)eval::category_of(scene);
  (void)nbv::simulated_bin_box(scene, 40.0);  // bench-nbv's and (the same entry) bench-detect's bin box
}

}  // namespace binfuse::fuzz
