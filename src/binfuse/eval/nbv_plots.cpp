#include "binfuse/eval/nbv_plots.h"

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>

#include "binfuse/core/error.h"
#include "binfuse/eval/line_plot.h"

namespace binfuse::eval {

namespace {

// Labels short enough for line_plot's legend box.
const std::pair<const char*, const char*> kStrategies[] = {{"nbv", "next-best-view"},
                                                           {"dome", "dome order"},
                                                           {"random", "random (5 seeds)"},
                                                           {"coverage", "coverage"},
                                                           {"oracle", "oracle"}};

// One metric of one bin: a series per strategy, and the all-view value as a flat line over the
// checkpoints. Empty when no strategy has a number for it.
std::vector<PlotSeries> metric_series(const nlohmann::json& pooled, const std::string& bin, const std::string& key) {
  std::vector<PlotSeries> series;
  double x0 = 0.0, x1 = 0.0;
  bool any = false;
  for (const auto& [strategy, label] : kStrategies) {
    const auto& curves = pooled["curves"];
    if (!curves.contains(strategy) || !curves[strategy].contains(bin)) continue;
    PlotSeries s{label, {}, {}};
    for (const auto& p : curves[strategy][bin]) {
      if (!p.contains(key) || !p[key].is_number()) continue;
      s.x.push_back(p["views"].get<double>());
      s.y.push_back(p[key].get<double>());
    }
    if (s.x.empty()) continue;
    x0 = any ? std::min(x0, s.x.front()) : s.x.front();
    x1 = any ? std::max(x1, s.x.back()) : s.x.back();
    any = true;
    series.push_back(std::move(s));
  }
  if (any && pooled.contains("all_views") && pooled["all_views"].contains(bin)) {
    const auto& all = pooled["all_views"][bin];
    if (all.contains(key) && all[key].is_number()) {
      const double v = all[key].get<double>();
      series.push_back({"all views fused", {x0, x1}, {v, v}});
    }
  }
  return series;
}

}  // namespace

std::vector<std::filesystem::path> write_nbv_plots(const std::filesystem::path& img_dir, const nlohmann::json& pooled,
                                                   const std::string& where) {
  require(pooled.is_object() && pooled.contains("curves") && pooled["curves"].is_object(),
          "the pooled next-best-view results have no curves", where, "give bench-nbv's --out-json file or results.json");
  std::filesystem::create_directories(img_dir);
  std::vector<std::filesystem::path> written;
  for (const std::string bin : {"full", "low", "total"}) {
    for (const auto& [key, name, axis, from_zero] :
         {std::tuple{"completeness_pct", "completeness", "completeness (% of the truth seen in all views)", false},
          std::tuple{"detection_pct", "detection", "PPF detection rate (%)", true}}) {
      const auto series = metric_series(pooled, bin, key);
      if (series.empty()) continue;
      const auto file = img_dir / ("nbv_" + std::string(name) + "_" + bin + ".png");
      write_line_plot(file, series,
                      {std::string(key == std::string("completeness_pct") ? "Completeness" : "Detection") +
                           " against views, " + (bin == "total" ? std::string("all bins") : bin + " bins"),
                       "views fused", axis, 720, 440, from_zero});
      written.push_back(file);
    }
  }
  require(!written.empty(), "the pooled next-best-view results have no points", where,
          "run bench-nbv on some scenes first");
  return written;
}

}  // namespace binfuse::eval
