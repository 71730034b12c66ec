#include "binfuse/eval/table1.h"

#include "binfuse/eval/scene_evaluation.h"

#include <cmath>
#include <map>
#include <string>

namespace binfuse::eval {

namespace {

struct Pool {
  double distance_sum = 0.0;
  double inliers = 0.0, outliers = 0.0, evaluated = 0.0, samples = 0.0, reached = 0.0;
  int scenes = 0;
  void add(const nlohmann::json& m) {
    const double inl = m.value("inliers", 0.0);
    const auto& md = m["mean_distance_mm"];
    if (md.is_number() && inl > 0) distance_sum += md.get<double>() * inl;
    inliers += inl;
    outliers += m.value("outliers", 0.0);
    evaluated += m.value("evaluated_vertices", 0.0);
    samples += m.value("truth_samples", 0.0);
    reached += m.value("truth_samples_reached", 0.0);
    ++scenes;
  }
  nlohmann::json to_json() const {
    auto ratio = [](double a, double b, double scale) {
      return b > 0 ? nlohmann::json(scale * a / b) : nlohmann::json(nullptr);
    };
    return {{"mean_distance_mm", ratio(distance_sum, inliers, 1.0)},
            {"outlier_pct", ratio(outliers, samples, 100.0)},
            {"outlier_pct_of_vertices", ratio(outliers, evaluated, 100.0)},
            {"completeness_pct", ratio(reached, samples, 100.0)},
            {"scenes", scenes}};
  }
};

}  // namespace

nlohmann::json make_table1(const std::vector<nlohmann::json>& scenes) {
  std::map<std::string, std::map<std::string, std::map<std::string, Pool>>> pools;  // bin, category, method
  for (const auto& s : scenes) {
    const std::string bin = s.value("bin", std::string("unknown"));
    const std::string category = category_key(s.value("category", std::string("other")));
    for (const auto& [method, m] : s["methods"].items()) {
      for (const std::string& b : {bin, std::string("total")}) {
        if (b != "total" && b != "full" && b != "low") continue;
        pools[b][category][method].add(m);
        pools[b]["all"][method].add(m);
      }
    }
  }
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [bin, categories] : pools)
    for (const auto& [category, methods] : categories)
      for (const auto& [method, pool] : methods) t[bin][category][method] = pool.to_json();
  return t;
}

nlohmann::json make_convergence_table(const std::vector<nlohmann::json>& scenes) {
  // bin -> method -> views -> (sum, count)
  std::map<std::string, std::map<std::string, std::map<size_t, std::pair<double, int>>>> acc;
  for (const auto& s : scenes) {
    const std::string bin = s.value("bin", std::string("unknown"));
    for (const auto& [method, m] : s["methods"].items()) {
      if (!m.contains("convergence")) continue;
      for (const auto& p : m["convergence"]) {
        if (!p["mean_abs_error_mm"].is_number()) continue;
        auto& cell = acc[bin][method][p["views"].get<size_t>()];
        cell.first += p["mean_abs_error_mm"].get<double>();
        ++cell.second;
      }
    }
  }
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [bin, methods] : acc)
    for (const auto& [method, points] : methods) {
      nlohmann::json curve = nlohmann::json::array();
      for (const auto& [views, cell] : points)
        curve.push_back({{"views", views}, {"mean_abs_error_mm", cell.first / cell.second}, {"scenes", cell.second}});
      t[bin][method] = curve;
    }
  return t;
}

}  // namespace binfuse::eval
