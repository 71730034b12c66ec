#include "binfuse/eval/nbv_plots.h"

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>

#include "binfuse/core/error.h"
#include "binfuse/eval/line_plot.h"
#include "binfuse/eval/nbv_benchmark.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::eval {

namespace {

// Each strategy keeps its colour (its index in kNbvStrategies) whichever strategies a file holds.
constexpr int kAllViewsColour = static_cast<int>(std::size(kNbvStrategies));

// One metric of one bin: a series per strategy, and the all-view value as a flat line over the
// checkpoints. Empty when no strategy has a number for it. Points without a numeric views or value
// are left out.
std::vector<PlotSeries> metric_series(const nlohmann::json& pooled, const std::string& bin, const std::string& key) {
  std::vector<PlotSeries> series;
  double x0 = 0.0, x1 = 0.0;
  bool any = false;
  const auto& curves = pooled["curves"];
  const size_t seeds =
      pooled.contains("settings") && pooled["settings"].contains("random_seeds") && pooled["settings"]["random_seeds"].is_array()
          ? pooled["settings"]["random_seeds"].size()
          : 0;
  for (int k = 0; k < static_cast<int>(std::size(kNbvStrategies)); ++k) {
    const auto& [strategy, label] = kNbvStrategies[k];
    if (!curves.contains(strategy) || !curves[strategy].is_object() || !curves[strategy].contains(bin) ||
        !curves[strategy][bin].is_array())
      continue;
    PlotSeries s{label, {}, {}, k};
    if (std::string(strategy) == "random" && seeds > 0) s.name = "random (" + std::to_string(seeds) + " seeds)";
    for (const auto& p : curves[strategy][bin]) {
      if (!p.is_object() || !p.contains("views") || !p["views"].is_number() || !p.contains(key) || !p[key].is_number())
        continue;
      s.x.push_back(p["views"].get<double>());
      s.y.push_back(p[key].get<double>());
    }
    if (s.x.empty()) continue;
    const auto [lo, hi] = std::minmax_element(s.x.begin(), s.x.end());
    x0 = any ? std::min(x0, *lo) : *lo;
    x1 = any ? std::max(x1, *hi) : *hi;
    any = true;
    series.push_back(std::move(s));
  }
  if (any && pooled.contains("all_views") && pooled["all_views"].is_object() && pooled["all_views"].contains(bin)) {
    const auto& all = pooled["all_views"][bin];
    if (all.is_object() && all.contains(key) && all[key].is_number()) {
      const double v = all[key].get<double>();
      series.push_back({"all views fused", {x0, x1}, {v, v}, kAllViewsColour});
    }
  }
  return series;
}

}  // namespace

std::vector<std::filesystem::path> write_nbv_plots(const std::filesystem::path& img_dir, const nlohmann::json& pooled,
                                                   const std::string& where) {
  require(pooled.is_object() && pooled.contains("curves") && pooled["curves"].is_object(),
          "the pooled next-best-view results have no curves", where, "give bench-nbv's --out-json file or results.json");
  io::check_output_folder(img_dir, "");  // a file in its place: a binfuse::Error naming it
  struct Plot {
    std::filesystem::path file;
    std::vector<PlotSeries> series;
    PlotConfig config;
  };
  std::vector<Plot> plots;
  for (const std::string bin : {"full", "low", "total"}) {
    for (const auto& [key, name, axis, from_zero] :
         {std::tuple{"completeness_pct", "completeness", "completeness (% of the truth seen in all views)", false},
          std::tuple{"detection_pct", "detection", "PPF detection rate (%)", true}}) {
      auto series = metric_series(pooled, bin, key);
      if (series.empty()) continue;
      const std::string title = std::string(key == std::string("completeness_pct") ? "Completeness" : "Detection") +
                                " against views, " + (bin == "total" ? std::string("all bins") : bin + " bins");
      // The curves rise with the views: the legend goes to the lower right, clear of them.
      plots.push_back({img_dir / ("nbv_" + std::string(name) + "_" + bin + ".png"), std::move(series),
                       {title, "views fused", axis, 720, 440, from_zero, true}});
    }
  }
  require(!plots.empty(), "the pooled next-best-view results have no points", where,
          "run bench-nbv on some scenes first");
  io::create_output_folder(img_dir, "");  // only once there is something to draw
  std::vector<std::filesystem::path> written;
  for (const auto& p : plots) {
    write_line_plot(p.file, p.series, p.config);
    written.push_back(p.file);
  }
  return written;
}

}  // namespace binfuse::eval
