// binfuse report: a self-contained HTML report of a results folder (docs/report.md).
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "binfuse/core/error.h"
#include "binfuse/core/parallel.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/report/report_html.h"
#include "command.h"

namespace binfuse::cli {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string results, out, viewer_js;
  int threads = 0;
  report::ReportConfig config;
};

// <dir of the binfuse executable>/../share/binfuse/report_viewer.js (the build tree's layout).
fs::path default_viewer_js() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path().parent_path() / "share" / "binfuse" / "report_viewer.js";
}

void run(ReportArgs& a) {
  require(!a.out.empty(), "no output file given", "--out", "give --out report.html");
  require(fs::path(a.out).extension() == ".html", "the report must be an .html file", "--out",
          "give a name ending in .html");
  io::check_output_file(a.out, "--out");  // folder and path before the report is built (F14)
  require(a.config.view >= 0, "the view index must be 0 or more", "--view", "use 0 for the top-centre view");
  require(a.config.viewer.max_triangles >= 1000, "too few triangles for a useful viewer", "--max-triangles",
          "use 1000 or more (default 120000)");
  ThreadLimit threads(a.threads);
  a.config.viewer_js = a.viewer_js.empty() ? default_viewer_js() : fs::path(a.viewer_js);
  if (!a.viewer_js.empty())
    require(fs::is_regular_file(a.config.viewer_js), "no such file", "--viewer-js",
            "pass the bundle that the build writes to build/release/share/binfuse/report_viewer.js");
  const report::ReportInputs inputs = report::discover_report_inputs(a.results);
  report::check_picture_view(inputs, a.config.view, a.config.figure_scenes);  // before the report is built (F11)
  const report::ReportSummary s = report::write_html_report(inputs, a.out, a.config);
  std::cout << fmt::format("report: {} scenes ({} with pictures, {} with a 3D viewer), {:.1f} MB -> {}\n", s.scenes,
                           s.figure_scenes, s.viewers, static_cast<double>(s.bytes) / 1e6, a.out);
  if (!s.missing.empty()) {
    std::cout << fmt::format("missing ({}):\n", s.missing.size());
    for (const auto& m : s.missing) std::cout << "  - " << m << "\n";
  }
}

const RegisterCommand reg("report", [](CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* sub = app.add_subcommand(
      "report", "self-contained HTML report of a results folder: tables, pictures, plots, 3D viewer (docs/report.md)");
  sub->add_option("results", a->results, "results folder: out/demo (make demo) or out/bench-recon (make bench-recon)")
      ->required();
  sub->add_option("--out", a->out, "the HTML file to write")->required();
  sub->add_option("--figure-scenes", a->config.figure_scenes, "scenes with pictures (the first ones)")
      ->capture_default_str();
  sub->add_option("--viewer-scenes", a->config.viewer_scenes, "scenes with a 3D viewer (the first ones with meshes)")
      ->capture_default_str();
  sub->add_option("--view", a->config.view, "view index of the pictures (0: top-centre view of simulated scenes)")
      ->capture_default_str();
  sub->add_option("--max-triangles", a->config.viewer.max_triangles,
                  "per mesh in the viewer; larger meshes are decimated (the full PLY is linked)")
      ->capture_default_str();
  sub->add_option("--viewer-js", a->viewer_js, "the bundled viewer script (default: <build>/share/binfuse/report_viewer.js)");
  sub->add_option("--title", a->config.title, "title of the page")->capture_default_str();
  sub->add_option("--threads", a->threads, "worker threads (0 = all)")->capture_default_str();
  sub->callback([a] { run(*a); });
});

}  // namespace
}  // namespace binfuse::cli
