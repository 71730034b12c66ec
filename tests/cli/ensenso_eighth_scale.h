// A hand-written ROBI camera folder shared by the CLI tests: the Ensenso at 1/8 scale
// (160 x 128), with the intrinsics of ../shared/data/robi-sample, written as plain text so that
// the tests do not depend on binfuse's own writer.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace binfuse::test {

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// <dir>/cam/Ensenso_{LEFT,RIGHT,DEPTH}.yml (depth unit 1/32 mm, baseline 101.18 mm).
inline void write_ensenso_eighth_scale_cameras(const std::filesystem::path& dir) {
  const std::string common = "depth_unit: 0.03125\nwidth: 160\nheight: 128\nfx: 135.387131\nfy: 135.387131\n";
  const std::string rest = "cy: 63.679649\nbaseline: 101.1839\ndisparity_shift: 0\n";
  write_text(dir / "cam/Ensenso_LEFT.yml", common + "cx: 47.415859\n" + rest);
  write_text(dir / "cam/Ensenso_RIGHT.yml", common + "cx: 91.999580\n" + rest);
  write_text(dir / "cam/Ensenso_DEPTH.yml", common + "cx: 47.415859\n" + rest);
}

}  // namespace binfuse::test
