// `binfuse report`: one self-contained HTML file from a results folder (docs/report.md): the
// tables beside the paper's figures (Table 1, Table 2), the convergence plots (Fig. 8), per scene
// the pictures of one view (Fig. 3, Fig. 5) with the sparsification curves, and an interactive 3D
// viewer of the fused meshes and detected poses (Fig. 9, Fig. 10). Images are inlined as PNG data,
// plots as SVG, the viewer (three.js, bundled by web/build.mjs) as one script: it opens offline.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "binfuse/report/report_figures.h"
#include "binfuse/report/report_inputs.h"
#include "binfuse/report/report_viewer.h"

namespace binfuse::report {

struct ReportConfig {
  size_t figure_scenes = 8;    // scenes with pictures (the first ones, in object / scene order)
  size_t viewer_scenes = 3;    // scenes with a 3D viewer (the first ones that have meshes)
  int view = 0;                // the view of the pictures (0: the top-centre view of simulated scenes)
  std::filesystem::path viewer_js;  // the bundled viewer; empty or missing: no 3D viewer (listed)
  std::string title = "binfuse report";
  FigureConfig figures;
  ViewerConfig viewer;
};

struct ReportSummary {
  size_t scenes = 0, figure_scenes = 0, viewers = 0;
  std::vector<std::string> missing;
  size_t bytes = 0;
};

// Writes the report to `out` atomically (a failed run leaves an older report as it was).
ReportSummary write_html_report(const ReportInputs& inputs, const std::filesystem::path& out,
                                const ReportConfig& config);

}  // namespace binfuse::report
