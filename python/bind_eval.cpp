// binfuse.simulate, binfuse.PpfModel, binfuse.detect, binfuse.evaluate_mesh: the simulator
// (sim::simulate), the PPF detector (pose::detect over a model from eval::load_model or trained
// from arrays) and the Table-1 evaluation of a mesh (eval::evaluate_mesh). The defaults are those
// of `binfuse simulate`, `binfuse detect` and `binfuse eval --mesh`, so the same inputs give the
// CLI's numbers.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "binfuse/core/error.h"
#include "binfuse/eval/detection_inputs.h"
#include "binfuse/eval/scene_evaluation.h"
#include "binfuse/io/ply.h"
#include "binfuse/io/robi.h"
#include "binfuse/pose/ppf_detector.h"
#include "binfuse/pose/ppf_model.h"
#include "binfuse/sim/generator.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

namespace fs = std::filesystem;

// A trained PPF model and the vertices ADD / ADD-S would use (eval::LoadedModel).
struct PyPpfModel {
  eval::LoadedModel loaded;
};

py::array_t<float> points_to_array(const std::vector<Eigen::Vector3f>& points) {
  py::array_t<float> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  if (!points.empty()) std::memcpy(a.mutable_data(), points.data()->data(), points.size() * sizeof(Eigen::Vector3f));
  return a;
}

pose::PpfModelConfig model_config(double sampling_ratio, int angle_bins, double max_pair_table_mb) {
  pose::PpfModelConfig c;
  c.set_sampling_ratio(sampling_ratio);  // a ratio under the ICP's 0.01 takes the ICP's with it
  c.angle_bins = angle_bins;
  c.max_pair_table_mb = max_pair_table_mb;
  c.validate("PpfModel");
  return c;
}

bool is_path(const py::handle& obj) {
  return py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__");
}

// A 3-vector of finite numbers (a viewpoint, a crop corner).
Eigen::Vector3d vector3(const py::handle& obj, const std::string& name) {
  const std::string fix = "pass three numbers x, y, z in mm (a tuple, a list or a numpy array)";
  std::vector<double> v;
  try {
    v = obj.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw Error("got a " + python_type_name(obj) + ", not three numbers", name, fix);
  }
  require(v.size() == 3, "got " + std::to_string(v.size()) + " numbers, not 3", name, fix);
  const Eigen::Vector3d out(v[0], v[1], v[2]);
  require(out.allFinite(), "a coordinate is not finite", name, fix);
  return out;
}

py::dict metrics_dict(const eval::SceneEvaluation& e) {
  const eval::MethodEvaluation& r = e.methods.at(0);
  const eval::SurfaceMetrics& s = r.metrics;
  py::dict d;
  d["method"] = r.method;
  d["scene"] = e.scene;
  d["object"] = e.object;
  d["category"] = e.category;
  d["bin"] = e.bin;
  d["truth"] = e.truth_source;
  d["views"] = e.views;
  d["truth_samples_drawn"] = e.truth_samples_drawn;
  // SurfaceMetrics (the keys of `binfuse eval --json`; NaN where the CLI writes null).
  d["mean_distance_mm"] = s.mean_distance_mm;
  d["outlier_pct"] = s.outlier_pct;
  d["outlier_pct_of_vertices"] = s.outlier_pct_of_vertices;
  d["completeness_pct"] = s.completeness_pct;
  d["reconstructed_vertices"] = s.reconstructed_vertices;
  d["evaluated_vertices"] = s.evaluated_vertices;
  d["bin_vertices"] = s.bin_vertices;
  d["inliers"] = s.inliers;
  d["outliers"] = s.outliers;
  d["truth_samples"] = s.truth_samples;
  d["truth_samples_reached"] = s.truth_samples_reached;
  d["seconds"] = s.seconds;
  d["warnings"] = s.warnings;
  d["vertices"] = r.vertices;
  d["triangles"] = r.triangles;
  return d;
}

}  // namespace

void bind_eval(py::module_& m) {
  // ---- simulate ----
  const sim::SimulationConfig sim_defaults;
  m.def(
      "simulate",
      [](const fs::path& out_dir, const std::string& object, const std::optional<fs::path>& model_file,
         const std::string& material, const std::string& bin, int scenes, int first_scene, int views, double scale,
         uint64_t seed, int parts, bool pose_noise, bool overwrite, bool previews, const std::string& matcher) {
        sim::SimulationConfig c;
        c.out_dir = out_dir;
        c.object = object;
        if (model_file) c.model_file = *model_file;
        c.material = material;
        c.bin = bin;
        c.scenes = scenes;
        c.first_scene = first_scene;
        require(views >= 0, "views must be >= 0 (0 = the whole dome), got " + std::to_string(views), "views",
                "use 0 for all views or for example 12");
        c.views = views;
        c.scale = scale;
        c.seed = seed;
        c.num_parts = parts;
        c.pose_noise = pose_noise;
        c.overwrite = overwrite;
        c.previews = previews;
        c.matcher.mode = matcher;
        std::vector<sim::SceneSummary> summaries;
        {
          py::gil_scoped_release nogil;
          summaries = sim::simulate(c);
        }
        std::vector<fs::path> dirs;
        for (const auto& s : summaries) dirs.push_back(s.scene_dir);
        return dirs;
      },
      py::arg("out_dir"), py::kw_only(), py::arg("object") = sim_defaults.object, py::arg("model_file") = py::none(),
      py::arg("material") = sim_defaults.material, py::arg("bin") = sim_defaults.bin,
      py::arg("scenes") = sim_defaults.scenes, py::arg("first_scene") = sim_defaults.first_scene,
      py::arg("views") = sim_defaults.views, py::arg("scale") = sim_defaults.scale, py::arg("seed") = sim_defaults.seed,
      py::arg("parts") = sim_defaults.num_parts, py::arg("pose_noise") = sim_defaults.pose_noise,
      py::arg("overwrite") = sim_defaults.overwrite, py::arg("previews") = sim_defaults.previews,
      py::arg("matcher") = sim_defaults.matcher.mode,
      "Simulates ROBI-like bin scenes (SPEC §11; `binfuse simulate` with the same arguments writes the same files) "
      "into <out_dir>/<Object>/Scene_<n>; returns the scene folders. views = 0: the whole dome (88 full / 42 low); "
      "scale 1 = 1280x1024, 0.5, 0.25.");

  // ---- PPF model and detector ----
  const pose::PpfModelConfig model_defaults;
  py::class_<PyPpfModel>(m, "PpfModel",
                         "A trained PPF model (SPEC §10.1, Drost et al. 2010): samples at tau_d = sampling_ratio x d "
                         "with normals and the pair-feature table.")
      .def_static(
          "train",
          [](const py::object& points, const py::object& normals, double sampling_ratio, int angle_bins,
             double max_pair_table_mb) {
            PointCloud cloud;
            cloud.points = points_from_array(points, "points");
            if (!normals.is_none())
              cloud.normals = points_from_array(normals, "normals", static_cast<py::ssize_t>(cloud.points.size()));
            const pose::PpfModelConfig c = model_config(sampling_ratio, angle_bins, max_pair_table_mb);
            PyPpfModel out;
            {
              py::gil_scoped_release nogil;
              cloud.validate("points");
              out.loaded.vertices = cloud.points;
              out.loaded.ppf = pose::train_ppf_model(cloud, c, "points", "PpfModel");
            }
            return out;
          },
          py::arg("points"), py::arg("normals") = py::none(), py::kw_only(),
          py::arg("sampling_ratio") = model_defaults.sampling_ratio, py::arg("angle_bins") = model_defaults.angle_bins,
          py::arg("max_pair_table_mb") = model_defaults.max_pair_table_mb,
          "Trains from a cloud: points (n, 3) float32 mm, model frame; normals (n, 3) float32 unit, or None "
          "(PCA normals oriented away from the centroid).")
      .def_static(
          "from_mesh",
          [](const PyMesh& mesh, double sampling_ratio, int angle_bins, double max_pair_table_mb) {
            const pose::PpfModelConfig c = model_config(sampling_ratio, angle_bins, max_pair_table_mb);
            PyPpfModel out;
            {
              py::gil_scoped_release nogil;
              out.loaded.vertices = mesh.mesh->vertices;
              out.loaded.ppf = pose::train_ppf_model(*mesh.mesh, c, "mesh", "PpfModel");
            }
            return out;
          },
          py::arg("mesh"), py::kw_only(), py::arg("sampling_ratio") = model_defaults.sampling_ratio,
          py::arg("angle_bins") = model_defaults.angle_bins, py::arg("max_pair_table_mb") = model_defaults.max_pair_table_mb,
          "Trains from a binfuse.Mesh (surface samples, normals from the triangle winding).")
      .def_static(
          "from_file",
          [](const fs::path& path, double scale_to_mm, const std::optional<fs::path>& cache, double sampling_ratio,
             int angle_bins, double max_pair_table_mb) {
            const pose::PpfModelConfig c = model_config(sampling_ratio, angle_bins, max_pair_table_mb);
            PyPpfModel out;
            {
              py::gil_scoped_release nogil;
              out.loaded = eval::load_model(path, scale_to_mm, c, cache.value_or(fs::path()), "PpfModel");
            }
            return out;
          },
          py::arg("path"), py::kw_only(), py::arg("scale_to_mm") = 1.0, py::arg("cache") = py::none(),
          py::arg("sampling_ratio") = model_defaults.sampling_ratio, py::arg("angle_bins") = model_defaults.angle_bins,
          py::arg("max_pair_table_mb") = model_defaults.max_pair_table_mb,
          "The model `binfuse detect --model` uses: a trained .ppf file, a PLY (mesh, or cloud without faces) or "
          "any CAD file assimp reads, coordinates x scale_to_mm; cache: a .ppf file reused when it matches.")
      .def(
          "save",
          [](const PyPpfModel& p, const fs::path& path) {
            py::gil_scoped_release nogil;
            pose::save_ppf_model(path, p.loaded.ppf);
          },
          py::arg("path"), "Writes the trained model (.ppf, the CLI's --model-cache format).")
      .def_property_readonly("diameter_mm", [](const PyPpfModel& p) { return p.loaded.ppf.diameter_mm; })
      .def_property_readonly("sampling_ratio", [](const PyPpfModel& p) { return p.loaded.ppf.config.sampling_ratio; })
      .def_property_readonly("num_samples", [](const PyPpfModel& p) { return p.loaded.ppf.points.size(); })
      .def_property_readonly("num_pairs", [](const PyPpfModel& p) { return p.loaded.ppf.pair_count(); })
      .def_property_readonly("from_cache", [](const PyPpfModel& p) { return p.loaded.from_cache; })
      .def_property_readonly("points", [](const PyPpfModel& p) { return points_to_array(p.loaded.ppf.points); },
                             "the model's samples (a copy), (n, 3) float32, mm")
      .def_property_readonly("normals", [](const PyPpfModel& p) { return points_to_array(p.loaded.ppf.normals); })
      .def_property_readonly("vertices", [](const PyPpfModel& p) { return points_to_array(p.loaded.vertices); },
                             "the model's vertices (the ADD / ADD-S points), (n, 3) float32, mm")
      .def("__repr__", [](const PyPpfModel& p) {
        return "PpfModel(diameter_mm=" + std::to_string(p.loaded.ppf.diameter_mm) +
               ", samples=" + std::to_string(p.loaded.ppf.points.size()) +
               ", pairs=" + std::to_string(p.loaded.ppf.pair_count()) + ")";
      });

  py::class_<pose::PoseHypothesis>(m, "Hypothesis", "One detected pose (highest score first).")
      .def_property_readonly("pose", [](const pose::PoseHypothesis& h) { return pose_to_array(h.T_scene_model); },
                             "T_scene_object, 4x4 float64, mm (refined when ICP ran)")
      .def_property_readonly("unrefined_pose",
                             [](const pose::PoseHypothesis& h) { return pose_to_array(h.T_unrefined); })
      .def_readonly("score", &pose::PoseHypothesis::score, "summed votes of the pose cluster")
      .def_readonly("votes", &pose::PoseHypothesis::votes)
      .def_readonly("cluster_size", &pose::PoseHypothesis::cluster_size)
      .def_readonly("refined", &pose::PoseHypothesis::refined)
      .def_property_readonly("icp_rmse_mm", [](const pose::PoseHypothesis& h) { return h.icp.rmse_mm; })
      .def_property_readonly("icp_converged", [](const pose::PoseHypothesis& h) { return h.icp.converged; })
      .def("__repr__", [](const pose::PoseHypothesis& h) {
        const Eigen::Vector3d t = h.T_scene_model.translation();
        return "Hypothesis(score=" + std::to_string(h.score) + ", t=(" + std::to_string(t.x()) + ", " +
               std::to_string(t.y()) + ", " + std::to_string(t.z()) + "))";
      });

  const pose::PpfConfig detect_defaults;
  m.def(
      "detect",
      [](const PyPpfModel& model, const py::object& points, const py::object& normals, int top, bool refine_icp,
         const py::object& viewpoint, const py::object& crop_min, const py::object& crop_max, int reference_step,
         bool recompute_normals) {
        require(top >= 1, "top must be at least 1 (got " + std::to_string(top) + ")", "top",
                "ask for 1 or more hypotheses");
        require(crop_min.is_none() == crop_max.is_none(), "give both crop_min and crop_max, or neither", "crop_min",
                "pass the crop box's two corners (mm, scene frame)");
        PointCloud scene;
        scene.points = points_from_array(points, "points");
        if (!normals.is_none())
          scene.normals = points_from_array(normals, "normals", static_cast<py::ssize_t>(scene.points.size()));
        pose::PpfConfig c;
        c.model = model.loaded.ppf.config;
        c.max_hypotheses = top;
        c.refine_icp = refine_icp;
        c.viewpoint = vector3(viewpoint, "viewpoint");
        if (!crop_min.is_none())
          c.crop_box = Eigen::AlignedBox3f(vector3(crop_min, "crop_min").cast<float>(),
                                           vector3(crop_max, "crop_max").cast<float>());
        c.reference_point_step = reference_step;
        c.recompute_normals = recompute_normals;
        pose::PpfDetection det;
        {
          py::gil_scoped_release nogil;
          scene.validate("points");
          det = pose::detect(model.loaded.ppf, scene, c, "points");
        }
        return det.hypotheses;
      },
      py::arg("model"), py::arg("points"), py::arg("normals") = py::none(), py::kw_only(), py::arg("top") = 10,
      py::arg("refine_icp") = detect_defaults.refine_icp, py::arg("viewpoint") = py::make_tuple(0.0, 0.0, 0.0),
      py::arg("crop_min") = py::none(), py::arg("crop_max") = py::none(),
      py::arg("reference_step") = detect_defaults.reference_point_step,
      py::arg("recompute_normals") = detect_defaults.recompute_normals,
      "6D poses of the model in a scene cloud (SPEC §10.1; `binfuse detect` on a PLY of these points gives the same "
      "poses): points (n, 3) float32 mm; normals (n, 3) float32, or None (PCA normals turned to `viewpoint`). "
      "Returns up to `top` binfuse.Hypothesis, highest score first; .pose is T_scene_object (4x4, mm).");

  // ---- evaluate_mesh ----
  const eval::TruthConfig truth_defaults;
  const eval::SurfaceMetricsConfig metrics_defaults;
  m.def(
      "evaluate_mesh",
      [](const py::object& scene, const py::object& mesh, const std::optional<std::vector<long>>& views,
         const std::optional<std::string>& name, double inlier_distance_mm, double sample_spacing_mm,
         const std::string& truth_visibility) {
        std::optional<io::RobiScene> read;
        const io::RobiScene* s = nullptr;
        if (py::isinstance<io::RobiScene>(scene)) {
          s = &scene.cast<const io::RobiScene&>();
        } else if (is_path(scene)) {
          const fs::path dir = scene.cast<fs::path>();
          py::gil_scoped_release nogil;
          read = io::read_robi_scene(dir);
          s = &*read;
        } else {
          throw Error("got a " + python_type_name(scene) + ", not a scene", "scene",
                      "pass binfuse.read_robi_scene(path) or the scene folder's path");
        }
        std::shared_ptr<const Mesh> reconstruction;
        std::string method = name.value_or("mesh");
        if (py::isinstance<PyMesh>(mesh)) {
          reconstruction = mesh.cast<const PyMesh&>().mesh;
        } else if (is_path(mesh)) {
          const fs::path file = mesh.cast<fs::path>();
          if (!name) method = file.stem().string();
          py::gil_scoped_release nogil;
          reconstruction = std::make_shared<const Mesh>(io::read_ply_mesh(file));
        } else {
          throw Error("got a " + python_type_name(mesh) + ", not a mesh", "mesh",
                      "pass a binfuse.Mesh (extract_mesh(), Mesh.load_ply) or the path of a PLY file");
        }
        std::vector<size_t> selected;
        for (long v : views.value_or(std::vector<long>{})) {
          require(v >= 0 && static_cast<size_t>(v) < s->views.size(),
                  "view " + std::to_string(v) + " is out of range (the scene has " + std::to_string(s->views.size()) +
                      " views)",
                  "views", "use indices 0 <= view < len(scene), or None for all views");
          selected.push_back(static_cast<size_t>(v));
        }
        require(!views || !selected.empty(), "views is empty", "views", "pass None for all views");
        eval::TruthConfig truth;
        truth.sample_spacing_mm = sample_spacing_mm;
        truth.visibility = eval::truth_visibility_from_string(truth_visibility, "truth_visibility");
        eval::SurfaceMetricsConfig metrics;
        metrics.inlier_distance_mm = inlier_distance_mm;
        eval::SceneEvaluation e;
        {
          py::gil_scoped_release nogil;
          truth.validate();
          metrics.validate();
          e = eval::evaluate_mesh(*s, *reconstruction, method, selected, truth, metrics);
        }
        return metrics_dict(e);
      },
      py::arg("scene"), py::arg("mesh"), py::kw_only(), py::arg("views") = py::none(), py::arg("name") = py::none(),
      py::arg("inlier_distance_mm") = metrics_defaults.inlier_distance_mm,
      py::arg("sample_spacing_mm") = truth_defaults.sample_spacing_mm,
      py::arg("truth_visibility") = std::string(eval::to_string(truth_defaults.visibility)),
      "Table-1 metrics (SPEC §9: mean distance of inliers, outlier %, completeness %) of a mesh (binfuse.Mesh or "
      "PLY path, mm, world frame) against a ROBI scene's ground truth (binfuse.RobiScene or its folder), as "
      "`binfuse eval SCENE --mesh M.ply --json` writes them. views: indices whose visibility counts (None: all).");
}

}  // namespace binfuse::python
