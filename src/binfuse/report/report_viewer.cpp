#include "binfuse/report/report_viewer.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include "binfuse/fusion/method.h"
#include "binfuse/eval/truth_surface.h"
#include "binfuse/geometry/mesh_decimation.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/ply.h"
#include "binfuse/report/base64.h"

namespace binfuse::report {

namespace {

constexpr const char* kDistance = "distance_to_truth_mm";

template <typename T>
std::string b64(const std::vector<T>& v) {
  return base64_encode(v.data(), v.size() * sizeof(T));
}

nlohmann::json mesh_json(const Mesh& m, const std::vector<std::string>& scalars) {
  std::vector<float> positions;
  positions.reserve(m.vertices.size() * 3);
  for (const auto& v : m.vertices) positions.insert(positions.end(), {v.x(), v.y(), v.z()});
  std::vector<uint32_t> indices;
  indices.reserve(m.triangles.size() * 3);
  for (const auto& t : m.triangles) indices.insert(indices.end(), t.begin(), t.end());
  nlohmann::json j = {{"positions", b64(positions)}, {"indices", b64(indices)}, {"vertices", m.vertices.size()},
                      {"triangles", m.triangles.size()}, {"scalars", nlohmann::json::object()}};
  for (const auto& name : scalars) {
    const auto it = m.vertex_attributes.find(name);
    if (it != m.vertex_attributes.end()) j["scalars"][name] = b64(it->second);
  }
  return j;
}

// Fusion methods: the label of the one table (fusion/method.h).
std::string pretty_method(const std::string& m) {
  if (m == "gt-mesh" || m == "truth") return "Truth";
  return fusion::method_label(m);
}

// The triangles whose three vertices lie in the box, re-indexed (attributes and normals kept).
Mesh crop_mesh(const Mesh& in, const Eigen::AlignedBox3f& box) {
  std::vector<int64_t> index(in.vertices.size(), -1);
  Mesh out;
  for (size_t i = 0; i < in.vertices.size(); ++i) {
    if (!box.contains(in.vertices[i])) continue;
    index[i] = static_cast<int64_t>(out.vertices.size());
    out.vertices.push_back(in.vertices[i]);
    if (!in.normals.empty()) out.normals.push_back(in.normals[i]);
    for (const auto& [name, values] : in.vertex_attributes) out.vertex_attributes[name].push_back(values[i]);
  }
  for (const auto& [name, values] : in.vertex_attributes) out.vertex_attributes[name];  // keep empty ones too
  for (const Triangle& t : in.triangles)
    if (index[t[0]] >= 0 && index[t[1]] >= 0 && index[t[2]] >= 0)
      out.triangles.push_back({static_cast<uint32_t>(index[t[0]]), static_cast<uint32_t>(index[t[1]]),
                               static_cast<uint32_t>(index[t[2]])});
  return out;
}

// The part's surface, about n uniform samples (model frame, mm).
std::vector<float> model_points(const std::filesystem::path& model_file, size_t n) {
  const Mesh model = io::import_cad(model_file);
  const double area = model.surface_area();
  std::vector<Eigen::Vector3f> samples;
  std::vector<int32_t> labels;
  if (area > 0.0) {
    const std::vector<int32_t> ones(model.triangles.size(), 1);
    eval::sample_surface(model, ones, std::sqrt(area / static_cast<double>(std::max<size_t>(n, 1))), 7, samples, labels);
  }
  if (samples.empty()) samples = model.vertices;
  std::vector<float> out;
  const size_t stride = std::max<size_t>(1, samples.size() / std::max<size_t>(n, 1));
  for (size_t i = 0; i < samples.size(); i += stride) out.insert(out.end(), {samples[i].x(), samples[i].y(), samples[i].z()});
  return out;
}

// The detected poses of one input: {"model_points", "hypotheses": [{"T", "correct", "score"}]}.
nlohmann::json poses_json(const std::filesystem::path& file, const std::vector<float>& points, size_t max_poses,
                          std::string& summary) {
  const nlohmann::json j = io::read_json_file(file);
  nlohmann::json hyps = nlohmann::json::array();
  size_t correct = 0, labelled = 0, total = 0;
  if (j.contains("hypotheses") && j["hypotheses"].is_array()) {
    for (const auto& h : j["hypotheses"]) {
      if (!h.contains("T_world_object") || !h["T_world_object"].is_array() || h["T_world_object"].size() != 16) continue;
      ++total;
      nlohmann::json o = {{"T", h["T_world_object"]}, {"score", h.value("score", 0.0)}};
      if (h.contains("correct") && h["correct"].is_boolean()) {
        o["correct"] = h["correct"];
        ++labelled;
        if (h["correct"].get<bool>()) ++correct;
      }
      if (hyps.size() < max_poses) hyps.push_back(o);
    }
  }
  summary = labelled > 0 ? fmt::format("{} poses, {} correct (green), {} wrong (red)", total, correct, labelled - correct)
                         : fmt::format("{} poses (no truth: blue)", total);
  return {{"model_points", b64(points)}, {"hypotheses", hyps}, {"summary", summary}, {"file", file.string()}};
}

}  // namespace

ViewerPayload make_viewer_payload(const ReportScene& entry, const io::RobiScene* scene, const ViewerConfig& config) {
  ViewerPayload out;
  geometry::DecimationConfig dec;
  dec.max_triangles = config.max_triangles;
  // The truth: the simulator's exact meshes, or the TSDF of GT_Depth_Raw of real data.
  std::unique_ptr<eval::TruthSurface> truth;
  if (scene != nullptr) {
    try {
      eval::TruthConfig tc;
      tc.sample_spacing_mm = 5.0;  // only the surface is used here, not the samples
      truth = std::make_unique<eval::TruthSurface>(eval::load_truth(*scene, {0}, tc));
    } catch (const std::exception& e) {
      out.missing.push_back(fmt::format("{}: no truth mesh ({}): no truth panel, no distances", entry.key(), e.what()));
    }
  }
  std::vector<float> points;
  if (!entry.poses.empty()) {
    if (scene == nullptr) {
      out.missing.push_back(entry.key() + ": poses found but no ROBI scene (for the part's model): not drawn");
    } else {
      try {
        points = model_points(scene->object_model_path(), config.model_points);
      } catch (const std::exception& e) {
        out.missing.push_back(fmt::format("{}: the part's model could not be read ({}): poses not drawn", entry.key(),
                                          e.what()));
      }
    }
  }
  // The fused meshes reach far over the table around the bin: the viewer shows the truth's box.
  Eigen::AlignedBox3f box;
  if (truth) {
    for (const auto& v : truth->surface->mesh().vertices) box.extend(v);
    box.min().array() -= static_cast<float>(config.crop_margin_mm);
    box.max().array() += static_cast<float>(config.crop_margin_mm);
  }
  const std::vector<std::string> scalars = {"sigma", "inlier_probability", kDistance};
  const auto add_panel = [&](const std::string& method, Mesh mesh, const std::string& full_path,
                             const std::string& pose_input) {
    nlohmann::json panel = {{"title", pretty_method(method)}, {"method", method}};
    if (truth && method != "truth") {
      const size_t before = mesh.num_triangles();
      mesh = crop_mesh(mesh, box);
      if (mesh.num_triangles() < before)
        out.notes.push_back(fmt::format("{} {}: {} of {} triangles inside the truth's box + {:.0f} mm", entry.key(),
                                        pretty_method(method), mesh.num_triangles(), before, config.crop_margin_mm));
      std::vector<float> d(mesh.vertices.size());
      tbb::parallel_for(size_t{0}, mesh.vertices.size(), [&](size_t i) {
        const auto c = truth->surface->closest(mesh.vertices[i], 50.0f);
        d[i] = c.found ? c.distance : std::numeric_limits<float>::quiet_NaN();
      });
      mesh.vertex_attributes[kDistance] = std::move(d);
    }
    const auto r = geometry::decimate_mesh(mesh, dec);
    if (r.cell_mm > 0.0)
      out.notes.push_back(fmt::format("{} {}: {} triangles shown of {} (vertex clustering, {:.2f} mm cells){}",
                                      entry.key(), pretty_method(method), r.mesh.num_triangles(), r.input_triangles,
                                      r.cell_mm, full_path.empty() ? "" : "; full resolution: " + full_path));
    panel["mesh"] = mesh_json(r.mesh, scalars);
    panel["full_triangles"] = r.input_triangles;
    if (!full_path.empty()) out.full_meshes.emplace_back(pretty_method(method), full_path);
    const auto p = entry.poses.find(pose_input);
    if (p != entry.poses.end() && !points.empty()) {
      try {
        std::string summary;
        panel["poses"] = poses_json(p->second, points, config.max_poses, summary);
        panel["poses_summary"] = summary;
      } catch (const std::exception& e) {
        out.missing.push_back(fmt::format("{}: {} could not be read ({})", entry.key(), p->second.string(), e.what()));
      }
    }
    out.data["panels"].push_back(panel);
  };
  for (const auto& method : config.methods) {
    const auto it = entry.meshes.find(method);
    if (it == entry.meshes.end()) continue;
    try {
      Mesh mesh = io::read_ply_mesh(it->second);
      if (mesh.empty()) {
        out.missing.push_back(fmt::format("{}: {} has no vertex", entry.key(), it->second.string()));
        continue;
      }
      add_panel(method, std::move(mesh), it->second.string(), method);
    } catch (const std::exception& e) {
      out.missing.push_back(fmt::format("{}: {} could not be read ({}): not shown", entry.key(), it->second.string(),
                                        e.what()));
    }
  }
  if (truth) add_panel("truth", truth->surface->mesh(), "", "gt-mesh");
  out.data["scalar_ranges"] = {{"sigma", {0.0, config.sigma_max_mm}},
                               {"inlier_probability", {0.0, 1.0}},
                               {kDistance, {0.0, config.distance_max_mm}}};
  out.data["scalar_labels"] = {{"none", "shaded"},
                               {"sigma", "sigma (mm)"},
                               {"inlier_probability", "inlier probability"},
                               {kDistance, "distance to the truth (mm)"}};
  out.data["default_colour_by"] = truth ? kDistance : "sigma";
  if (!out.data.contains("panels")) out.data["panels"] = nlohmann::json::array();
  return out;
}

}  // namespace binfuse::report
