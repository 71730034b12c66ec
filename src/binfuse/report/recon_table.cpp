#include "binfuse/report/recon_table.h"

#include <fmt/format.h>

namespace binfuse::report {

std::string format_scene_table(const eval::SceneEvaluation& e) {
  std::string s = fmt::format("{} ({} bin, {}), {} views; truth: {}, {} object samples seen ({} drawn)\n", e.scene,
                              e.bin, e.category, e.views, e.truth_source, e.truth_samples, e.truth_samples_drawn);
  s += fmt::format("{:<15} {:>10} {:>10} {:>12} {:>10} {:>10} {:>9}\n", "method", "mean [mm]", "outl. [%]",
                   "outl./v [%]", "compl. [%]", "vertices", "fuse [s]");
  for (const auto& r : e.methods) {
    const auto& m = r.metrics;
    s += fmt::format("{:<15} {:>10.3f} {:>10.2f} {:>12.2f} {:>10.1f} {:>10} {:>9.2f}\n", r.method, m.mean_distance_mm,
                     m.outlier_pct, m.outlier_pct_of_vertices, m.completeness_pct, r.vertices, r.fuse_seconds);
  }
  s += "paper (ROBI, Table 1 total):";
  for (const auto& p : kPaperTable1)
    s += fmt::format("  {} {:.2f} mm / {:.2f} % / {:.1f} %", p.method, p.mean_distance_mm, p.outlier_pct,
                     p.completeness_pct);
  s += "\n";
  return s;
}

}  // namespace binfuse::report
