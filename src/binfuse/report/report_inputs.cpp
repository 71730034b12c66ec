#include "binfuse/report/report_inputs.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"

namespace binfuse::report {
namespace fs = std::filesystem;

namespace {

int scene_number(const std::string& scene) {
  int n = 0;
  bool digits = false;
  for (const char c : scene) {
    if (c >= '0' && c <= '9') {
      n = n * 10 + (c - '0');
      digits = true;
    } else if (digits) {
      break;
    }
  }
  return n;
}

// A results JSON that cannot be parsed is reported, not fatal: the rest of the report still comes.
nlohmann::json try_read_json(const fs::path& path, std::vector<std::string>& missing) {
  try {
    return io::read_json_file(path);
  } catch (const std::exception& e) {
    missing.push_back(fmt::format("{} could not be read ({}): its part of the report is left out", path.string(),
                                  e.what()));
    return nullptr;
  }
}

// Method meshes in a folder: <method>.ply where the stem has no '_' (psdf_inlier_probability.ply
// and the like are colour copies for other viewers).
std::map<std::string, fs::path> meshes_in(const fs::path& dir) {
  std::map<std::string, fs::path> meshes;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return meshes;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".ply") continue;
    const std::string stem = e.path().stem().string();
    if (stem.find('_') != std::string::npos) continue;
    meshes[stem] = e.path();
  }
  return meshes;
}

}  // namespace

ReportInputs discover_report_inputs(const fs::path& root) {
  std::error_code ec;
  require(fs::is_directory(root, ec), "not a folder", root.string(),
          "pass the folder of a run: out/demo (make demo) or out/bench-recon (make bench-recon)");
  ReportInputs in;
  in.root = fs::absolute(root);
  // Scenes: data/<Object>/<Scene> ROBI folders, and any scene named by a per-scene result.
  std::map<std::string, ReportScene> scenes;
  const fs::path data = root / "data";
  if (fs::is_directory(data, ec)) {
    for (const auto& obj : fs::directory_iterator(data, ec)) {
      if (!obj.is_directory()) continue;
      for (const auto& sc : fs::directory_iterator(obj.path(), ec)) {
        if (!sc.is_directory() || !io::looks_like_robi_scene(sc.path())) continue;
        ReportScene s;
        s.object = obj.path().filename().string();
        s.scene = sc.path().filename().string();
        s.scene_dir = fs::absolute(sc.path());
        scenes[s.key()] = s;
      }
    }
  }
  const auto scene_for = [&](const std::string& object, const std::string& scene) -> ReportScene& {
    ReportScene& s = scenes[object + "/" + scene];
    s.object = object;
    s.scene = scene;
    return s;
  };
  // bench-recon layout.
  const fs::path fused = root / "fused";
  if (fs::is_directory(fused, ec)) {
    for (const auto& obj : fs::directory_iterator(fused, ec)) {
      if (!obj.is_directory()) continue;
      for (const auto& sc : fs::directory_iterator(obj.path(), ec)) {
        if (!sc.is_directory()) continue;
        auto meshes = meshes_in(sc.path());
        if (!meshes.empty()) scene_for(obj.path().filename().string(), sc.path().filename().string()).meshes = meshes;
      }
    }
  }
  const fs::path results = root / "results";
  if (fs::is_directory(results, ec)) {
    for (const auto& f : fs::directory_iterator(results, ec)) {
      if (f.path().extension() != ".json") continue;
      nlohmann::json j = try_read_json(f.path(), in.missing);
      if (!j.is_object() || !j.contains("scene") || !j["scene"].is_string()) continue;
      const std::string key = j["scene"].get<std::string>();  // "<Object>/<Scene>"
      const auto slash = key.find('/');
      if (slash == std::string::npos) continue;
      scene_for(key.substr(0, slash), key.substr(slash + 1)).evaluation = std::move(j);
    }
  }
  // Demo layout: one scene, its meshes and eval.json at the top.
  const auto top_meshes = meshes_in(root);
  const bool has_eval = fs::is_regular_file(root / "eval.json", ec);
  if (!top_meshes.empty() || has_eval) {
    if (scenes.size() == 1) {
      ReportScene& s = scenes.begin()->second;
      for (const auto& [m, p] : top_meshes) s.meshes.emplace(m, p);
      if (has_eval && s.evaluation.is_null()) s.evaluation = try_read_json(root / "eval.json", in.missing);
    } else {
      in.missing.push_back(fmt::format(
          "{}: meshes / eval.json at the top but {} scenes under data/: cannot tell which scene they belong to",
          root.string(), scenes.size()));
    }
  }
  // Detection: bench-detect's table and per-scene poses of either layout.
  const fs::path table2 = root / "detect" / "table2.json";
  if (fs::is_regular_file(table2, ec)) in.detection = try_read_json(table2, in.missing);
  const fs::path poses = root / "detect" / "poses";
  if (fs::is_directory(poses, ec)) {
    for (const auto& f : fs::directory_iterator(poses, ec)) {
      if (f.path().extension() != ".json") continue;
      const std::string stem = f.path().stem().string();  // <Object>_<Scene>_<input>
      for (auto& [key, s] : scenes) {
        const std::string prefix = s.object + "_" + s.scene + "_";
        if (stem.rfind(prefix, 0) == 0 && stem.size() > prefix.size()) s.poses[stem.substr(prefix.size())] = f.path();
      }
    }
  }
  // The docs folder: bench-recon's merged tables and the speed benchmarks.
  if (fs::is_regular_file(root / "results.json", ec)) in.results = try_read_json(root / "results.json", in.missing);
  const fs::path bench = root / "bench";
  if (fs::is_directory(bench, ec)) {
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(bench, ec))
      if (f.path().extension() == ".json") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      nlohmann::json j = try_read_json(f, in.missing);
      if (j.is_object() && j.contains("benchmarks") && j["benchmarks"].is_array())
        in.benchmarks.emplace_back(f.stem().string(), std::move(j));
    }
  }
  for (auto& [key, s] : scenes) in.scenes.push_back(std::move(s));
  std::sort(in.scenes.begin(), in.scenes.end(), [](const ReportScene& a, const ReportScene& b) {
    if (a.object != b.object) return a.object < b.object;
    return scene_number(a.scene) < scene_number(b.scene);
  });
  // What is missing, in words.
  if (in.scenes.empty() && !in.results.is_object() && in.benchmarks.empty())
    in.missing.push_back(fmt::format("{}: no scene found (no data/<Object>/<Scene> ROBI folder, no fused/ meshes, no "
                                     "results/ JSON)",
                                     root.string()));
  // Scenes with data only (bench-recon's train split) beside scenes with results: one line, and
  // they get no section of their own (data_only).
  const bool any_results = std::any_of(in.scenes.begin(), in.scenes.end(), [](const ReportScene& s) {
    return !s.meshes.empty() || !s.evaluation.is_null() || !s.poses.empty();
  });
  std::vector<std::string> data_only;
  for (auto& s : in.scenes) {
    s.data_only = any_results && s.meshes.empty() && s.evaluation.is_null() && s.poses.empty();
    if (s.data_only) data_only.push_back(s.key());
  }
  if (!data_only.empty())
    in.missing.push_back(fmt::format("{} scenes have data but no results (not fused or evaluated, e.g. a training "
                                     "split): left out: {}",
                                     data_only.size(), fmt::join(data_only, ", ")));
  for (const auto& s : in.scenes) {
    if (s.data_only) continue;
    if (s.scene_dir.empty())
      in.missing.push_back(s.key() + ": no ROBI scene folder under data/: no images, no truth mesh");
    if (s.meshes.empty()) in.missing.push_back(s.key() + ": no fused meshes (<method>.ply): no 3D viewer");
    if (s.evaluation.is_null()) in.missing.push_back(s.key() + ": no evaluation JSON: not in Table 1");
  }
  const bool tables_in_results = in.results.is_object() && in.results.contains("table2");
  const bool any_poses = std::any_of(in.scenes.begin(), in.scenes.end(), [](const auto& s) { return !s.poses.empty(); });
  // With poses files the report has a per-scene detection table: Table 2 is not missed then.
  if (in.detection.is_null() && !tables_in_results && !any_poses)
    in.missing.push_back("detect/table2.json: no detection results (binfuse bench-detect): no Table 2");
  if (!any_poses && !in.scenes.empty())
    in.missing.push_back("detect/poses/: no detected poses (binfuse detect --truth, bench-detect --poses-dir): no pose overlays");
  return in;
}

void check_picture_view(const ReportInputs& inputs, int view, size_t figure_scenes) {
  if (figure_scenes == 0 || view < 0) return;
  size_t most = 0;
  std::string with_most;
  for (const ReportScene& s : inputs.scenes) {
    if (s.data_only || s.scene_dir.empty()) continue;
    size_t views = 0;
    try {
      views = io::read_robi_view_names(s.scene_dir).size();  // list.txt only: the report reads the scene
    } catch (const Error&) {
      continue;  // the report lists the scene as unreadable
    }
    if (views > static_cast<size_t>(view)) return;
    if (views > most || with_most.empty()) most = views, with_most = s.key();
  }
  if (with_most.empty()) return;
  throw Error(fmt::format("no scene has a view {}: the most views a scene has is {} ({})", view, most, with_most), "view",
              fmt::format("give a view index below {} (0: the top-centre view of simulated scenes)", most));
}

}  // namespace binfuse::report
