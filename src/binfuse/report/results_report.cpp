#include "binfuse/report/results_report.h"

#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <memory>

#include "binfuse/core/error.h"
#include "binfuse/fusion/method.h"
#include "binfuse/eval/detection_benchmark.h"
#include "binfuse/eval/line_plot.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
#include "binfuse/report/recon_table.h"

namespace binfuse::report {
namespace {

const std::vector<std::string> kBins = {"full", "low", "total"};
const std::vector<std::pair<std::string, std::string>> kCategories = {
    {"large_size", "Large Size"}, {"complex_shape", "Complex Shape"}, {"high_gloss", "High Gloss"}, {"all", "Total"}};
// (name, label) of every fusion method, from the one table (fusion/method.h).
const std::vector<std::pair<std::string, std::string>> kMethods = [] {
  std::vector<std::pair<std::string, std::string>> m;
  for (const auto method : fusion::all_fusion_methods()) m.emplace_back(fusion::to_string(method), fusion::method_label(method));
  return m;
}();

std::string cell(const nlohmann::json& j, const char* key, const char* format) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  return fmt::format(fmt::runtime(format), j[key].get<double>());
}

const nlohmann::json& at(const nlohmann::json& j, std::initializer_list<std::string> path) {
  static const nlohmann::json null;
  const nlohmann::json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return null;
    p = &(*p)[k];
  }
  return *p;
}

std::string table1_markdown(const nlohmann::json& t1) {
  const std::vector<std::string> main = {"tsdf", "tsdf-wthr", "psdf"};
  std::string s =
      "| Bin | Category | scenes | mean distance (mm): TSDF | W_thr | ours | outliers (%): TSDF | W_thr | ours | "
      "completeness (%): TSDF | W_thr | ours |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& bin : kBins)
    for (const auto& [cat, label] : kCategories) {
      if (at(t1, {bin, cat}).is_null()) continue;
      s += fmt::format("| {} | {} | {} |", bin, label, cell(at(t1, {bin, cat, "tsdf"}), "scenes", "{:.0f}"));
      for (const char* metric : {"mean_distance_mm", "outlier_pct", "completeness_pct"})
        for (const auto& m : main) {
          const bool bold = cat == "all" && bin == "total";
          const std::string v = cell(at(t1, {bin, cat, m}), metric,
                                     std::string(metric) == "mean_distance_mm" ? "{:.3f}" : "{:.2f}");
          s += fmt::format(fmt::runtime(bold ? " **{}** |" : " {} |"), v);
        }
      s += "\n";
    }
  s += "| paper (ROBI) | Total | 63 |";
  for (int metric = 0; metric < 3; ++metric)
    for (const auto& p : kPaperTable1)
      s += fmt::format(" {} |", metric == 0 ? fmt::format("{:.2f}", p.mean_distance_mm)
                                : metric == 1 ? fmt::format("{:.2f}", p.outlier_pct)
                                              : fmt::format("{:.1f}", p.completeness_pct));
  return s + "\n";
}

std::string ablation_markdown(const nlohmann::json& t1) {
  std::string s =
      "| Method | mean distance (mm) | outliers (% of truth samples) | outliers (% of evaluated vertices) | "
      "completeness (%) |\n|---|---|---|---|---|\n";
  for (const auto& [m, label] : kMethods) {
    const auto& j = at(t1, {"total", "all", m});
    if (j.is_null()) continue;
    s += fmt::format("| {} | {} | {} | {} | {} |\n", label, cell(j, "mean_distance_mm", "{:.3f}"),
                     cell(j, "outlier_pct", "{:.2f}"), cell(j, "outlier_pct_of_vertices", "{:.2f}"),
                     cell(j, "completeness_pct", "{:.2f}"));
  }
  return s;
}

std::string comparison_markdown(const nlohmann::json& t1) {
  const auto& w = at(t1, {"total", "all", "tsdf-wthr"});
  const auto& p = at(t1, {"total", "all", "psdf"});
  const auto& t = at(t1, {"total", "all", "tsdf"});
  if (!w.contains("mean_distance_mm") || !p.contains("mean_distance_mm") || !w["mean_distance_mm"].is_number() ||
      !p["mean_distance_mm"].is_number())
    return "";
  const double dw = w["mean_distance_mm"].get<double>(), dp = p["mean_distance_mm"].get<double>();
  const double gain = 100.0 * (dw - dp) / dw;
  std::string s = fmt::format(
      "Mean distance, ours against TSDF w/ W_thr: {:.3f} vs {:.3f} mm, {:+.1f} % (the paper: 0.34 vs 0.39 mm, "
      "12.8 % better).",
      dp, dw, gain);
  if (t.contains("outlier_pct") && t["outlier_pct"].is_number() && p["outlier_pct"].is_number())
    s += fmt::format(" Outliers, ours against TSDF: {:.2f} vs {:.2f} % of the truth samples (the paper: 1.57 vs 10.1 %).",
                     p["outlier_pct"].get<double>(), t["outlier_pct"].get<double>());
  return s + "\n";
}

std::string scenes_markdown(const nlohmann::json& scenes) {
  std::string s = "| Scene | bin | views | truth samples |";
  for (const auto& [m, label] : kMethods) s += " " + label + " |";
  s += "\n|---|---|---|---|";
  for (size_t i = 0; i < kMethods.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& sc : scenes) {
    s += fmt::format("| {} | {} | {} | {} |", sc.value("scene", std::string()), sc.value("bin", std::string()),
                     sc.value("views", 0), sc.value("truth_samples", 0));
    for (const auto& [m, label] : kMethods) {
      const auto& j = at(sc, {"methods", m});
      s += j.is_null() ? std::string(" - |")
                       : fmt::format(" {} / {} / {} |", cell(j, "mean_distance_mm", "{:.3f}"),
                                     cell(j, "outlier_pct", "{:.2f}"), cell(j, "completeness_pct", "{:.1f}"));
    }
    s += "\n";
  }
  return s;
}

std::string sweep_markdown(const nlohmann::json& train) {
  if (!train.contains("sweep")) return "";
  std::string s = fmt::format(
      "Train scenes: {}. Chosen: kappa {}, sigma_thr {} mm, pi_thr {} ({}). Reference TSDF w/ W_thr on the same "
      "scenes: {} mm / {} % / {} %.\n\n",
      fmt::join(train.value("train_scenes", std::vector<std::string>{}), ", "), train.value("kappa", 0.0),
      train.value("sigma_threshold_mm", 0.0), train.value("inlier_threshold", 0.0), train.value("rule", std::string()),
      cell(at(train, {"reference_tsdf_wthr"}), "mean_distance_mm", "{:.3f}"),
      cell(at(train, {"reference_tsdf_wthr"}), "outlier_pct", "{:.2f}"),
      cell(at(train, {"reference_tsdf_wthr"}), "completeness_pct", "{:.2f}"));
  s += "| kappa | sigma_thr (mm) | pi_thr | mean distance (mm) | outliers (%) | completeness (%) |\n|---|---|---|---|---|---|\n";
  for (const auto& p : train["sweep"]) {
    const bool chosen = p.value("kappa", 0.0) == train.value("kappa", -1.0) &&
                        p.value("sigma_threshold_mm", 0.0) == train.value("sigma_threshold_mm", -1.0) &&
                        p.value("inlier_threshold", 0.0) == train.value("inlier_threshold", -1.0);
    const auto& m = p["metrics"];
    s += fmt::format("| {}{} | {} | {} | {} | {} | {} |\n", p.value("kappa", 0.0), chosen ? " (chosen)" : "",
                     p.value("sigma_threshold_mm", 0.0), p.value("inlier_threshold", 0.0),
                     cell(m, "mean_distance_mm", "{:.3f}"), cell(m, "outlier_pct", "{:.2f}"),
                     cell(m, "completeness_pct", "{:.2f}"));
  }
  return s;
}

std::string table2_markdown(const nlohmann::json& t2) {
  if (!t2.is_object() || t2.empty()) return "";
  const std::vector<std::string>& inputs = eval::detection_inputs();  // Table 2's column order
  std::string s = "| Bin | Part | single view | TSDF | TSDF w/ W_thr | ours | GT mesh |\n|---|---|---|---|---|---|---|\n";
  for (const auto& bin : kBins) {
    if (!t2.contains(bin)) continue;
    for (const auto& [part, row] : t2[bin].items()) {
      s += fmt::format("| {} | {} |", bin, part);
      for (const auto& in : inputs)
        s += row.contains(in) && row[in].is_number() ? fmt::format(" {:.1f} |", row[in].get<double>()) : std::string(" - |");
      s += "\n";
    }
  }
  s += "| paper (ROBI) | total | 14.9 | 58.1 | 54.9 | 64.2 | 85.9 |\n";
  return s;
}

void write_plots(const std::filesystem::path& out, const nlohmann::json& convergence) {
  std::filesystem::create_directories(out / "img");
  for (const auto& [bin, methods] : convergence.items()) {
    std::vector<eval::PlotSeries> series;
    for (const auto& [m, label] : kMethods) {
      if (!methods.contains(m)) continue;
      eval::PlotSeries s{label, {}, {}};
      for (const auto& p : methods[m]) {
        s.x.push_back(p["views"].get<double>());
        s.y.push_back(p["mean_abs_error_mm"].get<double>());
      }
      series.push_back(std::move(s));
    }
    if (series.empty()) continue;
    eval::write_line_plot(out / "img" / ("results_convergence_" + bin + ".png"), series,
                          {"Convergence, " + bin + " bins (test split)", "views fused",
                           "mean |SDF error| of observed band voxels (mm)", 720, 440, true});
  }
}

// The signed distance the run fused with, in words; a results.json written before the setting
// existed fused with SPEC §6's projective distance.
std::string sdf_distance_words(const nlohmann::json& settings) {
  const nlohmann::json& fusion = settings.value("fusion", nlohmann::json::object());
  const std::string name = fusion.value("sdf_distance", std::string("projective"));
  const std::string clamp = "max " + at(fusion, {"max_incidence_deg"}).dump() + " deg";
  if (name == "incidence") return "incidence-scaled (F cos(theta), " + clamp + ")";
  if (name == "incidence-projective-band")
    return "incidence-scaled with the band on the projective distance (F cos(theta), " + clamp + "; voxels skipped where F < -t)";
  return name;
}

// The PSDF's tau floor when the run set one (PsdfParams::min_tau_mm; absent or 0: SPEC §7's tau).
std::string tau_floor_words(const nlohmann::json& settings) {
  const nlohmann::json& fusion = settings.value("fusion", nlohmann::json::object());
  const double floor = fusion.value("min_tau_mm", 0.0);
  return floor > 0.0 ? fmt::format(", PSDF tau floored at {} mm (min_tau_mm, not in SPEC §7; the constant-tau ablation keeps its constant)", floor) : "";
}

// The link from results.md in `out` to the nearest evaluation.md in it or a folder above it
// (docs/ itself: "evaluation.md"; an archived report in docs/<run>/report: "../../evaluation.md").
std::string evaluation_link(const std::filesystem::path& out) {
  std::error_code ec;
  const std::filesystem::path from = std::filesystem::absolute(out, ec);
  for (std::filesystem::path p = from; !ec && !p.empty(); p = p.parent_path()) {
    if (std::filesystem::exists(p / "evaluation.md", ec)) return (std::filesystem::relative(p, from, ec) / "evaluation.md").lexically_normal().generic_string();
    if (p == p.root_path()) break;
  }
  return "evaluation.md";
}

}  // namespace

std::string current_commit() {
  std::array<char, 128> buffer{};
  std::string result;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen("git rev-parse --short HEAD 2>/dev/null", "r"), pclose);
  if (!pipe) return "unknown";
  while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe.get()) != nullptr) result += buffer.data();
  while (!result.empty() && (result.back() == '\n' || result.back() == '\r')) result.pop_back();
  return result.empty() ? "unknown" : result;
}

void write_recon_report(const std::filesystem::path& out, const ReconReport& r) {
  std::filesystem::create_directories(out);
  const auto json_path = out / "results.json";
  nlohmann::json j = std::filesystem::exists(json_path) ? io::read_json_file(json_path) : nlohmann::json::object();
  j["table1"] = r.table1;
  j["convergence"] = r.convergence;
  j["train"] = r.train;
  j["recon_settings"] = r.settings;
  j["recon_commit"] = r.commit;
  j["recon_scenes"] = r.scenes;
  j["recon_missing"] = r.missing;
  if (r.phase_seconds.is_object()) j["recon_phase_seconds"] = r.phase_seconds;
  if (r.detection.is_object() && r.detection.contains("table2")) {
    j["table2"] = r.detection["table2"];
    j["detection"] = r.detection;
  }
  io::write_json_file(json_path, j, 1);
  write_plots(out, r.convergence);
  write_results_markdown(out);
}

void merge_results_section(const std::filesystem::path& path, const std::string& key, const nlohmann::json& value) {
  nlohmann::json j = std::filesystem::exists(path) ? io::read_json_file(path) : nlohmann::json::object();
  require(j.is_object(), "not a results.json object", path.string(),
          "pass bench-recon's results.json (or a new file name)");
  j[key] = value;
  io::write_json_file(path, j, 1);
}

void write_results_markdown(const std::filesystem::path& out) {
  const nlohmann::json j = io::read_json_file(out / "results.json");
  std::string md = "# Results\n\n";
  md += "Generated by `binfuse bench-recon` (and `binfuse bench-detect` for Table 2) from `results.json`; do not "
        "edit by hand. What the numbers mean and how they compare with the paper: [evaluation.md](" +
        evaluation_link(out) + ").\n\n";
  if (j.contains("table1")) {
    const auto& st = j.value("recon_settings", nlohmann::json::object());
    md += "## Table 1: reconstruction on the simulated benchmark (test split)\n\n";
    md += fmt::format(
        "Commit `{}`. Simulated ROBI-like data set: parts {}, {} full + {} low bins each, the first {} of each "
        "bin type for training; views per scene: {}; image scale {} ({}); scene n simulated with seed {} + n. Fusion: {} "
        "mm voxels, truncation {} mm, {} signed distance, W_thr {}{}; PSDF gate and kappa from the train split (below). Ground truth: the "
        "exact object meshes, object surface seen in at least one view, samples every {} mm (half a voxel, as SPEC §9's 0.25 mm for 0.5 mm voxels); inlier distance 2 mm. "
        "Metrics pooled over the scenes of a cell.\n\n",
        j.value("recon_commit", std::string("unknown")), fmt::join(st.value("parts", std::vector<std::string>{}), ", "),
        st.value("full_bins", 0), st.value("low_bins", 0), st.value("train_per_bin", 0),
        st.contains("views") ? st["views"].dump() : "?", st.value("scale", 0.0),
        st.value("scale", 0.0) == 1.0 ? "1280x1024, the paper's resolution"
                                      : "**" + st.value("preset", std::string("custom")) +
                                            " preset, below the paper's resolution: not comparable with the paper**",
        st.value("seed", 0),
        at(st, {"fusion", "voxel_size_mm"}).dump(), at(st, {"fusion", "truncation_mm"}).dump(),
        sdf_distance_words(st), at(st, {"fusion", "weight_threshold"}).dump(), tau_floor_words(st),
        at(st, {"truth_sample_spacing_mm"}).dump());
    md += table1_markdown(j["table1"]) + "\n" + comparison_markdown(j["table1"]) + "\n";
    md += "### Ablations (all test scenes)\n\n" + ablation_markdown(j["table1"]) + "\n";
    const auto missing = j.value("recon_missing", std::vector<std::string>{});
    if (!missing.empty()) md += fmt::format("Missing test scenes (no results yet): {}.\n\n", fmt::join(missing, ", "));
  }
  if (j.contains("convergence") && !j["convergence"].empty()) {
    md += "## Convergence (Fig. 8)\n\nMean absolute difference between the fused signed distance of the observed "
          "voxels within one voxel of the true surface and the exact signed distance, after each number of views, averaged "
          "over the test scenes.\n\n";
    for (const auto& [bin, methods] : j["convergence"].items())
      md += fmt::format("![convergence, {} bins](img/results_convergence_{}.png)\n\n", bin, bin);
  }
  if (j.contains("train") && j["train"].contains("sweep"))
    md += "## PSDF parameters chosen on the train split\n\n" + sweep_markdown(j["train"]) + "\n";
  if (j.contains("table2")) {
    md += "## Table 2: detection rate (%) with point pair features\n\n";
    if (j.contains("table2_note")) md += j["table2_note"].get<std::string>() + "\n\n";
    md += table2_markdown(j["table2"]) + "\n";
  }
  if (j.contains("recon_phase_seconds") || (j.contains("detection") && j["detection"].contains("run_seconds"))) {
    md += "## Run time per phase\n\nWall time of each phase as the programs measured it (a phase resumed after a kill "
          "adds the time of each run).\n\n| phase | runs | seconds | hours |\n|---|---|---|---|\n";
    double total = 0.0;
    auto row = [&](const std::string& phase, double seconds, int runs) {
      md += fmt::format("| {} | {} | {:.0f} | {:.2f} |\n", phase, runs, seconds, seconds / 3600.0);
      total += seconds;
    };
    const auto phases = j.value("recon_phase_seconds", nlohmann::json::object());
    for (const char* phase : {"simulate", "train", "test"})
      if (phases.contains(phase))
        row(phase, phases[phase].value("seconds", 0.0), phases[phase].value("runs", 0));
    if (j.contains("detection") && j["detection"].contains("run_seconds"))
      row("detect (bench-detect)", j["detection"]["run_seconds"].get<double>(), 1);
    md += fmt::format("| **total** | | {:.0f} | {:.2f} |\n\n", total, total / 3600.0);
  }
  if (j.contains("recon_scenes")) {
    md += "## Per scene (mean distance mm / outliers % / completeness %)\n\n" + scenes_markdown(j["recon_scenes"]) + "\n";
  }
  io::write_bytes_atomically(out / "results.md", md);
}

}  // namespace binfuse::report
