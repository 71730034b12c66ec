#include "binfuse/report/report_html.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "binfuse/fusion/method.h"
#include "binfuse/eval/detection_benchmark.h"
#include "binfuse/eval/nbv_benchmark.h"
#include "binfuse/eval/table1.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/report/recon_table.h"
#include "binfuse/report/results_report.h"
#include "binfuse/report/base64.h"
#include "binfuse/report/svg_plot.h"

namespace binfuse::report {
namespace fs = std::filesystem;

namespace {

// The fusion methods' names, from the one table (fusion/method.h).
const std::vector<std::string> kMethods = [] {
  std::vector<std::string> m;
  for (const auto method : fusion::all_fusion_methods()) m.push_back(fusion::to_string(method));
  return m;
}();
const std::vector<std::string>& kInputs = eval::detection_inputs();  // Table 2's columns
const std::map<std::string, std::string> kColours = {{"tsdf", "#1f77b4"},          {"tsdf-wthr", "#ff7f0e"},
                                                     {"psdf", "#2ca02c"},          {"psdf-const-pi", "#9467bd"},
                                                     {"psdf-const-tau", "#8c564b"}, {"confidence", "#2ca02c"},
                                                     {"mlm", "#9467bd"},           {"ncc", "#1f77b4"},
                                                     {"left_right", "#ff7f0e"},    {"optimal", "#444"}};

// Fusion methods: the label of the one table (fusion/method.h); the other inputs and curves here.
std::string method_label(const std::string& m) {
  if (fusion::find_fusion_method(m)) return fusion::method_label(m);
  static const std::map<std::string, std::string> labels = {
      {"single-view", "single view"}, {"gt-mesh", "GT mesh"},     {"confidence", "C (NCC + MLM, ours)"},
      {"mlm", "MLM alone"},       {"ncc", "NCC peak alone"},      {"left_right", "left-right consistency"},
      {"optimal", "optimal (by true error)"}};
  const auto it = labels.find(m);
  return it == labels.end() ? m : it->second;
}

std::string colour_of(const std::string& m) {
  const auto it = kColours.find(m);
  return it == kColours.end() ? "#333" : it->second;
}

std::string num(const nlohmann::json& j, const char* key, int decimals) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "&ndash;";
  return fmt::format("{:.{}f}", j[key].get<double>(), decimals);
}

std::string anchor_of(const std::string& key) {
  std::string a = "scene-";
  for (const char c : key) a += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return a;
}

const PaperFigures* paper_row(const std::string& method) {
  for (const auto& p : kPaperTable1)
    if (method == p.method) return &p;
  return nullptr;
}

std::string table1_html(const nlohmann::json& table1) {
  std::string h =
      "<table class=\"numbers\"><thead><tr><th>bin</th><th>method</th><th>scenes</th><th>mean distance (mm)</th>"
      "<th>paper</th><th>outliers (%)</th><th>paper</th><th>completeness (%)</th><th>paper</th></tr></thead><tbody>\n";
  for (const std::string bin : {"full", "low", "total"}) {
    if (!table1.contains(bin) || !table1[bin].contains("all")) continue;
    const auto& all = table1[bin]["all"];
    for (const auto& m : kMethods) {
      if (!all.contains(m)) continue;
      const auto& r = all[m];
      const PaperFigures* p = bin == "total" ? paper_row(m) : nullptr;
      const auto paper = [&](double v, int d) { return p ? fmt::format("{:.{}f}", v, d) : std::string("&ndash;"); };
      h += fmt::format(
          "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"paper\">{}</td><td>{}</td>"
          "<td class=\"paper\">{}</td><td>{}</td><td class=\"paper\">{}</td></tr>\n",
          m == "psdf" ? "ours" : "", bin, html_escape(method_label(m)), num(r, "scenes", 0), num(r, "mean_distance_mm", 3),
          paper(p ? p->mean_distance_mm : 0, 2), num(r, "outlier_pct", 2), paper(p ? p->outlier_pct : 0, 2),
          num(r, "completeness_pct", 1), paper(p ? p->completeness_pct : 0, 1));
    }
  }
  h += "</tbody></table>\n<p class=\"caption\">Pooled over the scenes (SPEC §9): mean distance of the inlier "
       "vertices to the truth, outliers per truth sample (distance &gt; 2 mm), completeness = truth samples within "
       "reach of a vertex. <span class=\"paper\">Paper</span>: Yang, Li &amp; Waslander, RA-L 2021, Table 1, all "
       "bins, on the real ROBI data (ours: the simulated twin).</p>\n";
  return h;
}

std::string table2_html(const nlohmann::json& det) {
  if (!det.is_object() || !det.contains("table2")) return {};
  const auto& t = det["table2"];
  std::string h = "<table class=\"numbers\"><thead><tr><th>bin</th><th>part</th>";
  for (const auto& in : kInputs) h += "<th>" + html_escape(method_label(in)) + "</th>";
  h += "</tr></thead><tbody>\n";
  for (const std::string bin : {"full", "low", "total"}) {
    if (!t.contains(bin) || !t[bin].is_object()) continue;
    for (const auto& [part, row] : t[bin].items()) {
      if (!row.is_object()) continue;
      h += fmt::format("<tr class=\"{}\"><td>{}</td><td>{}</td>", part == "total" ? "total" : "", bin, html_escape(part));
      for (const auto& in : kInputs) h += "<td>" + num(row, in.c_str(), 1) + "</td>";
      h += "</tr>\n";
    }
  }
  if (det.contains("paper_total_percent")) {
    h += "<tr class=\"paper\"><td>paper</td><td>total</td>";
    for (const auto& in : kInputs) h += "<td>" + num(det["paper_total_percent"], in.c_str(), 1) + "</td>";
    h += "</tr>\n";
  }
  h += "</tbody></table>\n<p class=\"caption\">Detection rate (%): instances found with error &lt; 0.1 d (ADD, "
       "ADD-S for symmetric parts) among the visible ones, top-k hypotheses, greedy one-to-one (SPEC §10.2). "
       "<span class=\"paper\">Paper</span>: Table 2.</p>\n";
  return h;
}

// Detection of the scenes' own pose files (e.g. the demo's), when there is no bench-detect table.
std::string pose_table_html(const std::vector<ReportScene>& scenes) {
  std::string rows;
  for (const auto& s : scenes)
    for (const auto& [input, file] : s.poses) {
      try {
        const nlohmann::json j = io::read_json_file(file);
        size_t correct = 0, hyps = 0;
        for (const auto& h : j.value("hypotheses", nlohmann::json::array())) {
          ++hyps;
          if (h.value("correct", false)) ++correct;
        }
        const std::string instances =
            j.contains("instances") && j["instances"].is_object() && j["instances"].contains("visible")
                ? j["instances"]["visible"].dump()
                : (j.contains("instances") && j["instances"].is_number() ? j["instances"].dump() : "&ndash;");
        rows += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                            html_escape(s.key()), html_escape(method_label(input)), hyps, correct, instances,
                            num(j, "detect_seconds", 2));
      } catch (const std::exception& e) {
        rows += fmt::format("<tr><td>{}</td><td>{}</td><td colspan=\"4\">unreadable: {}</td></tr>\n", html_escape(s.key()),
                            html_escape(input), html_escape(e.what()));
      }
    }
  if (rows.empty()) return {};
  return "<table class=\"numbers\"><thead><tr><th>scene</th><th>input</th><th>hypotheses</th><th>correct</th>"
         "<th>visible instances</th><th>time (s)</th></tr></thead><tbody>\n" +
         rows + "</tbody></table>\n";
}

std::string convergence_html(const nlohmann::json& conv) {
  std::string h;
  for (const std::string bin : {"full", "low"}) {
    if (!conv.contains(bin)) continue;
    SvgPlot p;
    p.title = fmt::format("Convergence, {} bins (Fig. 8)", bin);
    p.x_label = "views fused";
    p.y_label = "mean |signed distance error| (mm)";
    p.y_from_zero = true;
    p.width_px = 640;
    p.legend_width_px = 250;
    for (const auto& m : kMethods) {
      if (!conv[bin].contains(m)) continue;
      SvgSeries s{method_label(m), {}, {}, colour_of(m), m.find("const") != std::string::npos};
      for (const auto& pt : conv[bin][m]) {
        s.x.push_back(pt.value("views", 0.0));
        s.y.push_back(pt.value("mean_abs_error_mm", std::nan("")));
      }
      p.series.push_back(s);
    }
    h += render_svg_plot(p);
  }
  return h;
}

// results.json's nbv section (bench-nbv, docs/nbv.md): per bin type, completeness and the PPF
// detection rate against the number of views for every strategy (random: mean over seeds) with the
// all-view value as a flat line; for all bins together also mean distance and outliers. A plot
// whose points have no number (detection not measured: detection_pct null) is left out.
std::string nbv_html(const nlohmann::json& nbv) {
  if (!nbv.is_object() || !nbv.contains("curves") || !nbv["curves"].is_object()) return {};
  // One colour per entry of eval::kNbvStrategies.
  constexpr const char* colours[] = {"#d62728", "#7f7f7f", "#1f77b4", "#2ca02c", "#000000"};
  static_assert(std::size(colours) == std::size(eval::kNbvStrategies));
  const std::vector<std::tuple<std::string, std::string, bool>> metrics = {
      {"completeness_pct", "completeness (%)", true}, {"mean_distance_mm", "mean distance (mm)", false},
      {"outlier_pct", "outliers (% of truth)", false}, {"detection_pct", "detection rate (%)", true}};
  std::string h;
  for (const std::string bin : {"full", "low", "total"}) {
    for (const auto& [metric, label, always] : metrics) {
      if (!always && bin != "total") continue;
      SvgPlot p;
      p.title = fmt::format("{}, {} bins", label, bin == "total" ? "all" : bin);
      p.x_label = "views fused";
      p.y_label = label;
      p.y_from_zero = metric != "completeness_pct";
      p.legend_width_px = 190;
      double x_max = 0.0;
      bool any_number = false;
      for (size_t k = 0; k < std::size(eval::kNbvStrategies); ++k) {
        const auto& c = nbv["curves"];
        const std::string name = eval::kNbvStrategies[k].name;
        if (!c.contains(name) || !c[name].contains(bin)) continue;
        const std::string legend = name == "random" ? "random (mean of seeds)" : eval::kNbvStrategies[k].label;
        SvgSeries series{legend, {}, {}, colours[k], name == "oracle"};
        for (const auto& pt : c[name][bin]) {
          const auto& y = pt.contains(metric) ? pt[metric] : nlohmann::json();
          series.x.push_back(pt.value("views", 0.0));
          series.y.push_back(y.is_number() ? y.get<double>() : std::nan(""));
          any_number = any_number || y.is_number();
          x_max = std::max(x_max, series.x.back());
        }
        if (!series.x.empty()) p.series.push_back(series);
      }
      if (p.series.empty() || !any_number) continue;
      const auto& all = nbv.contains("all_views") && nbv["all_views"].contains(bin) ? nbv["all_views"][bin] : nlohmann::json();
      if (all.is_object() && all.contains(metric) && all[metric].is_number())
        p.series.push_back({"all views", {1.0, x_max}, {all[metric].get<double>(), all[metric].get<double>()}, "#9467bd", true});
      h += render_svg_plot(p);
    }
  }
  return h;
}

std::string sparsification_html(const nlohmann::json& s, const std::string& view) {
  if (!s.is_object() || !s.contains("measures")) return {};
  SvgPlot p;
  p.title = "Sparsification (" + view + ")";
  p.x_label = "fraction of pixels kept (most confident first)";
  p.y_label = "error rate of the kept pixels (%)";
  p.y_from_zero = true;
  const auto add = [&](const std::string& name, const nlohmann::json& c, bool dashed) {
    SvgSeries ser{fmt::format("{} (AUC {:.3f})", method_label(name), c.value("auc", 0.0)), {}, {}, colour_of(name),
                  dashed};
    for (size_t i = 0; i < c["kept_fraction"].size() && i < c["error_rate"].size(); ++i) {
      ser.x.push_back(c["kept_fraction"][i].get<double>());
      ser.y.push_back(100.0 * c["error_rate"][i].get<double>());
    }
    p.series.push_back(ser);
  };
  for (const std::string m : {"confidence", "mlm", "ncc", "left_right"})
    if (s["measures"].contains(m)) add(m, s["measures"][m], false);
  if (s.contains("optimal")) add("optimal", s["optimal"], true);
  p.width_px = 760;
  p.legend_width_px = 290;
  return render_svg_plot(p);
}

std::string scene_table_html(const nlohmann::json& e) {
  if (!e.is_object() || !e.contains("methods")) return {};
  std::string h =
      "<table class=\"numbers\"><thead><tr><th>method</th><th>mean distance (mm)</th><th>outliers (%)</th>"
      "<th>completeness (%)</th><th>vertices</th><th>fusion (s)</th></tr></thead><tbody>\n";
  for (const auto& m : kMethods) {
    if (!e["methods"].contains(m)) continue;
    const auto& r = e["methods"][m];
    h += fmt::format("<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     m == "psdf" ? "ours" : "", html_escape(method_label(m)), num(r, "mean_distance_mm", 3),
                     num(r, "outlier_pct", 2), num(r, "completeness_pct", 1), num(r, "vertices", 0),
                     num(r, "fuse_seconds", 1));
  }
  return h + "</tbody></table>\n";
}

std::string relative_link(const fs::path& target, const fs::path& report) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(target), fs::absolute(report).parent_path(), ec);
  return ec || rel.empty() ? target.string() : rel.generic_string();
}

// One Google Benchmark JSON as a table: name, real and CPU time, iterations, and the run's machine.
std::string benchmark_html(const std::string& name, const nlohmann::json& j) {
  const nlohmann::json ctx = j.value("context", nlohmann::json::object());
  std::string h = fmt::format("<h3>{}</h3>\n<p class=\"meta\">{} &middot; {} CPUs at {} MHz &middot; load {}</p>\n",
                              html_escape(name), html_escape(ctx.value("date", std::string("?"))),
                              ctx.value("num_cpus", 0), ctx.value("mhz_per_cpu", 0),
                              ctx.contains("load_avg") ? html_escape(ctx["load_avg"].dump()) : std::string("?"));
  h += "<table class=\"numbers\"><thead><tr><th>benchmark</th><th>real time</th><th>CPU time</th><th>unit</th>"
       "<th>iterations</th></tr></thead><tbody>\n";
  for (const auto& b : j["benchmarks"]) {
    if (!b.is_object() || b.value("run_type", std::string("iteration")) != "iteration") continue;
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     html_escape(b.value("name", std::string("?"))), num(b, "real_time", 3), num(b, "cpu_time", 3),
                     html_escape(b.value("time_unit", std::string(""))), num(b, "iterations", 0));
  }
  return h + "</tbody></table>\n";
}

// JSON inside <script type="application/json">: "</" must not end the element early.
std::string script_safe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += "\\";
  }
  return out;
}

std::string viewer_html(const ReportScene& s, const ViewerPayload& v, const fs::path& out) {
  std::string titles;
  for (const auto& p : v.data["panels"]) {
    std::string t = html_escape(p.value("title", std::string()));
    if (p.contains("poses_summary")) t += " <small>" + html_escape(p["poses_summary"].get<std::string>()) + "</small>";
    titles += "<span>" + t + "</span>";
  }
  std::string h = fmt::format(
      "<div class=\"binfuse-viewer\" id=\"viewer-{}\">\n<div class=\"viewer-controls\">Colour by <select "
      "class=\"colour-by\"><option value=\"none\">shaded</option></select> <label><input type=\"checkbox\" "
      "class=\"show-poses\" checked> detected poses</label> <span class=\"legend\"><span class=\"lo\"></span><span "
      "class=\"bar\"></span><span class=\"hi\"></span></span> <span class=\"hint\">drag: rotate, wheel: zoom, "
      "right-drag: pan (one camera for all panels)</span></div>\n<div class=\"panel-titles\">{}</div>\n<canvas></canvas>\n"
      "<script type=\"application/json\" class=\"binfuse-viewer-data\">{}</script>\n",
      anchor_of(s.key()), titles, script_safe(v.data.dump()));
  if (!v.notes.empty() || !v.full_meshes.empty()) {
    h += "<ul class=\"notes\">";
    for (const auto& n : v.notes) h += "<li>" + html_escape(n) + "</li>";
    for (const auto& [title, path] : v.full_meshes)
      h += fmt::format("<li>{}: full-resolution mesh <a href=\"{}\">{}</a></li>", html_escape(title),
                       html_escape(relative_link(path, out)), html_escape(fs::path(path).filename().string()));
    h += "</ul>\n";
  }
  return h + "</div>\n";
}

// Script text inside <script>: a literal "</script" would end the element early.
std::string script_safe_code(std::string js) {
  for (size_t at = js.find("</script"); at != std::string::npos; at = js.find("</script", at + 2)) js.replace(at, 2, "<\\/");
  return js;
}

constexpr const char* kStyle = R"CSS(
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 1500px; padding: 0 18px 40px; color: #222; }
h1 { margin-bottom: 4px; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 3px; margin-top: 34px; }
.meta { color: #555; font-size: 13px; } nav { display: flex; flex-wrap: wrap; gap: 4px 14px; font-size: 14px; }
table.numbers { border-collapse: collapse; font-size: 13px; margin: 8px 0; }
table.numbers th, table.numbers td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
table.numbers th { background: #f0f0f0; } table.numbers td:first-child, table.numbers td:nth-child(2) { text-align: left; }
tr.ours td { font-weight: bold; } tr.total td { background: #f7f7f7; } .paper { color: #8a4b00; }
td.paper { background: #fff7ec; } tr.paper td { background: #fff7ec; }
.caption { font-size: 12px; color: #555; max-width: 1100px; }
.missing { background: #fff4f4; border: 1px solid #e5b5b5; padding: 6px 14px; font-size: 13px; }
.figures { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
figure { margin: 0; } figure img { display: block; max-width: 100%; border: 1px solid #ccc; image-rendering: pixelated; }
figcaption { font-size: 12px; color: #444; max-width: 560px; }
.plots { display: flex; flex-wrap: wrap; gap: 16px; }
.binfuse-viewer { margin: 12px 0; border: 1px solid #ccc; padding: 6px; }
.binfuse-viewer canvas { width: 100%; height: 520px; display: block; }
.viewer-controls { font-size: 13px; margin-bottom: 4px; } .hint { color: #777; margin-left: 12px; }
.panel-titles { display: flex; font-size: 13px; font-weight: bold; } .panel-titles span { flex: 1; text-align: center; }
.panel-titles small { font-weight: normal; color: #555; }
.legend .bar { display: inline-block; width: 180px; height: 10px; vertical-align: middle; margin: 0 5px; border: 1px solid #999; }
.notes { font-size: 12px; color: #555; }
)CSS";

}  // namespace

ReportSummary write_html_report(const ReportInputs& inputs, const fs::path& out, const ReportConfig& config) {
  ReportSummary summary;
  summary.scenes = inputs.scenes.size();
  std::vector<std::string> missing = inputs.missing;
  std::string viewer_js;
  if (!config.viewer_js.empty()) {
    std::ifstream f(config.viewer_js, std::ios::binary);
    if (f) {
      std::stringstream ss;
      ss << f.rdbuf();
      viewer_js = ss.str();
    }
  }
  if (viewer_js.empty())
    missing.push_back(fmt::format("the 3D viewer's script ({}) is missing: run scripts/install-web-deps.sh and rebuild "
                                  "(make build), or pass --viewer-js",
                                  config.viewer_js.empty() ? std::string("none given") : config.viewer_js.string()));
  std::vector<nlohmann::json> evaluations;
  for (const auto& s : inputs.scenes)
    if (s.evaluation.is_object()) evaluations.push_back(s.evaluation);

  std::string body;
  // Tables and plots over all scenes: pooled from the per-scene evaluations, else bench-recon's
  // merged results.json (the docs folder).
  const bool from_results = evaluations.empty() && inputs.results.is_object() && inputs.results.contains("table1");
  if (!evaluations.empty() || from_results) {
    const nlohmann::json table1 = from_results ? inputs.results["table1"] : eval::make_table1(evaluations);
    const nlohmann::json convergence = from_results ? inputs.results.value("convergence", nlohmann::json::object())
                                                    : eval::make_convergence_table(evaluations);
    body += "<h2 id=\"table1\">Reconstruction (Table 1)</h2>\n";
    if (from_results)
      body += fmt::format("<p class=\"meta\">From results.json (bench-recon at commit {}).</p>\n",
                          html_escape(inputs.results.value("recon_commit", std::string("?"))));
    body += table1_html(table1);
    const std::string conv = convergence_html(convergence);
    if (!conv.empty())
      body += "<h2 id=\"convergence\">Convergence (Fig. 8)</h2>\n<div class=\"plots\">" + conv +
              "</div><p class=\"caption\">Mean absolute signed-distance error of the voxels in a one-voxel band "
              "around the truth after each number of views (docs/evaluation.md).</p>\n";
  }
  if (inputs.results.is_object() && inputs.results.contains("nbv")) {
    const std::string plots = nbv_html(inputs.results["nbv"]);
    if (!plots.empty())
      body += "<h2 id=\"nbv\">Next-best-view (bench-nbv)</h2>\n<div class=\"plots\">" + plots +
              "</div><p class=\"caption\">Metrics of the PSDF fused from the first N views of each order, pooled over "
              "the test scenes (docs/nbv.md); the dashed purple line is every view fused." +
              std::string(plots.find("detection rate (%)") == std::string::npos
                              ? ""
                              : " Detection rate: the instances the PPF detector finds in that mesh (bench-detect's "
                                "protocol, visib_fract &gt;= 0.5) over the bin's instances.") +
              "</p>\n";
  }
  const nlohmann::json& detection =
      inputs.detection.is_object() || !inputs.results.is_object() || !inputs.results.contains("detection")
          ? inputs.detection
          : inputs.results["detection"];
  const std::string t2 = table2_html(detection);
  const std::string pose_rows = pose_table_html(inputs.scenes);
  if (!t2.empty() || !pose_rows.empty()) {
    body += "<h2 id=\"table2\">Pose detection (Table 2)</h2>\n" + t2;
    if (!pose_rows.empty()) body += "<h3>Detected poses per scene</h3>\n" + pose_rows;
  }
  // Per scene.
  std::string nav_scenes;
  size_t viewers = 0, figures = 0;
  std::set<std::string> figured, viewed;
  size_t figure_candidates = 0, viewer_candidates = 0;
  for (const auto& s : inputs.scenes) {
    if (s.data_only) continue;
    if (!s.scene_dir.empty()) ++figure_candidates;
    if (!s.meshes.empty()) ++viewer_candidates;
  }
  for (const auto& s : inputs.scenes) {
    if (s.data_only) continue;
    // Pictures and viewers go to one scene per part first, so that a budget smaller than the
    // scene count still shows different parts (and bins).
    const bool want_figures = figures < config.figure_scenes && !s.scene_dir.empty() &&
                              (!figured.count(s.object) || figure_candidates <= config.figure_scenes);
    const bool want_viewer = viewers < config.viewer_scenes && !s.meshes.empty() &&
                             (!viewed.count(s.object) || viewer_candidates <= config.viewer_scenes);
    if (want_figures) figured.insert(s.object);
    if (want_viewer) viewed.insert(s.object);
    if (!want_figures && !want_viewer && s.evaluation.is_null()) continue;
    std::string h = fmt::format("<h2 id=\"{}\">{}</h2>\n", anchor_of(s.key()), html_escape(s.key()));
    nav_scenes += fmt::format("<a href=\"#{}\">{}</a>", anchor_of(s.key()), html_escape(s.key()));
    if (s.evaluation.is_object())
      h += fmt::format("<p class=\"meta\">{} bin, {}, {} views, truth: {}</p>\n",
                       html_escape(s.evaluation.value("bin", std::string("?"))),
                       html_escape(s.evaluation.value("category", std::string("?"))),
                       s.evaluation.value("views", 0), html_escape(s.evaluation.value("truth", std::string("?")))) +
           scene_table_html(s.evaluation);
    std::unique_ptr<io::RobiScene> scene;
    if (!s.scene_dir.empty() && (want_figures || want_viewer)) {
      try {
        scene = std::make_unique<io::RobiScene>(io::read_robi_scene(s.scene_dir));
      } catch (const std::exception& e) {
        missing.push_back(fmt::format("{}: the ROBI scene could not be read ({})", s.key(), e.what()));
      }
    }
    if (want_figures && scene) {
      const size_t view = static_cast<size_t>(std::max(0, config.view));
      if (view >= scene->views.size()) {
        missing.push_back(fmt::format("{}: no view {} (it has {}): no pictures", s.key(), view, scene->views.size()));
      } else {
        spdlog::info("report: pictures of {} {}", s.key(), scene->views[view].name);
        const SceneFigures f = make_scene_figures(*scene, view, config.figures);
        missing.insert(missing.end(), f.missing.begin(), f.missing.end());
        h += "<div class=\"figures\">";
        for (const auto& img : f.images)
          h += fmt::format("<figure><img alt=\"{0}\" src=\"data:image/png;base64,{1}\"><figcaption>{0}</figcaption>"
                           "</figure>\n",
                           html_escape(img.caption), base64_encode(img.png.data(), img.png.size()));
        h += "</div>\n";
        const std::string sp = sparsification_html(f.sparsification, f.view);
        if (!sp.empty())
          h += "<div class=\"plots\">" + sp +
               "</div><p class=\"caption\">Pixels sorted by confidence; a pixel is wrong when its disparity is off by "
               "more than 1 px. Lower is better; the dashed curve is the best any measure can do.</p>\n";
        ++figures;
      }
    }
    if (want_viewer) {
      spdlog::info("report: 3D viewer of {}", s.key());
      const ViewerPayload v = make_viewer_payload(s, scene.get(), config.viewer);
      missing.insert(missing.end(), v.missing.begin(), v.missing.end());
      if (v.data["panels"].empty()) {
        missing.push_back(s.key() + ": no mesh could be shown");
      } else if (viewer_js.empty()) {
        h += "<p class=\"missing\">3D viewer not available: its script was not bundled (see the list of missing "
             "parts).</p>\n";
      } else {
        h += viewer_html(s, v, out);
        ++viewers;
      }
    }
    body += h;
  }
  if (!inputs.benchmarks.empty()) {
    body += "<h2 id=\"speed\">Speed (make bench)</h2>\n<p class=\"caption\">Google Benchmark output of "
            "scripts/bench.sh, peers in the same process; docs/benchmarks.md has the ratios.</p>\n";
    for (const auto& [name, j] : inputs.benchmarks) body += benchmark_html(name, j);
  }
  summary.figure_scenes = figures;
  summary.viewers = viewers;

  std::string html = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                     html_escape(config.title) + "</title>\n<style>" + kStyle + "</style>\n</head><body>\n";
  html += fmt::format("<h1>{}</h1>\n<p class=\"meta\">{} &middot; {} scenes &middot; commit {}</p>\n",
                      html_escape(config.title), html_escape(inputs.root.string()), inputs.scenes.size(),
                      html_escape(current_commit()));
  html += "<nav><a href=\"#table1\">Table 1</a><a href=\"#convergence\">Fig. 8</a><a href=\"#table2\">Table 2</a>" +
          std::string(inputs.results.is_object() && inputs.results.contains("nbv") ? "<a href=\"#nbv\">NBV</a>" : "") +
          std::string(inputs.benchmarks.empty() ? "" : "<a href=\"#speed\">Speed</a>") + nav_scenes + "</nav>\n";
  if (!missing.empty()) {
    html += "<div class=\"missing\" id=\"missing\"><b>Missing from this report</b><ul>";
    for (const auto& m : missing) html += "<li>" + html_escape(m) + "</li>";
    html += "</ul></div>\n";
  }
  html += body;
  if (!viewer_js.empty() && viewers > 0) html += "<script>\n" + script_safe_code(viewer_js) + "\n</script>\n";
  else html += "<script>window.binfuseReport = {viewers: 0, errors: [], ready: true, measure: () => []};</script>\n";
  html += "</body></html>\n";
  io::write_bytes_atomically(out, html);
  summary.missing = missing;
  summary.bytes = html.size();
  return summary;
}

}  // namespace binfuse::report
