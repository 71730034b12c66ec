// binfuse.plan_views: next-best-view planning over a ROBI scene's captured views (issue 15,
// docs/nbv.md): the library's nbv::plan_robi_scene, the plan as the dict `binfuse nbv` writes.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "binfuse/core/error.h"
#include "binfuse/io/robi.h"
#include "binfuse/nbv/scene_plan.h"
#include "bindings.h"

namespace binfuse::python {

void bind_nbv(py::module_& m) {
  const nbv::ScenePlanConfig defaults;
  m.def(
      "plan_views",
      [](const std::filesystem::path& scene_dir, size_t budget, const std::optional<std::string>& start,
         double min_baseline_mm, const std::optional<std::vector<double>>& roi_mm, double voxel_mm,
         double truncation_mm, double kappa, int ray_stride_px, const std::optional<std::filesystem::path>& match_model,
         double min_tau_mm) {
        nbv::ScenePlanConfig c;
        c.plan.budget_views = budget;
        c.start_view = start.value_or("");
        c.plan.utility.min_baseline_mm = min_baseline_mm;
        c.plan.utility.ray_stride_px = ray_stride_px;
        if (roi_mm) {
          require(roi_mm->size() == 6, "the region needs 6 numbers", "roi_mm", "give [x0, y0, z0, x1, y1, z1] in mm");
          const auto& r = *roi_mm;
          c.plan.roi_mm = Eigen::AlignedBox3d(Eigen::Vector3d(r[0], r[1], r[2]), Eigen::Vector3d(r[3], r[4], r[5]));
        }
        c.fusion.grid.voxel_size_mm = voxel_mm;
        c.fusion.integration.truncation_mm = truncation_mm;
        c.fusion.psdf.kappa = kappa;
        c.fusion.psdf.min_tau_mm = min_tau_mm;  // as `binfuse nbv --min-tau-mm` (0 = SPEC §7's tau)
        if (match_model) c.match_model = *match_model;
        nbv::ScenePlan plan;
        std::string scene_name;
        {
          py::gil_scoped_release nogil;
          const io::RobiScene scene = io::read_robi_scene(scene_dir);
          scene_name = scene.scene_dir.string();
          plan = nbv::plan_robi_scene(scene, c);
        }
        const std::string json = nbv::plan_to_json(plan, scene_name, budget).dump();
        py::dict out = py::module_::import("json").attr("loads")(json);
        out["mesh"] = PyMesh{std::make_shared<Mesh>(std::move(plan.mesh))};
        return out;
      },
      py::arg("scene"), py::arg("budget") = defaults.plan.budget_views, py::arg("start") = py::none(),
      py::arg("min_baseline_mm") = defaults.plan.utility.min_baseline_mm, py::arg("roi_mm") = py::none(),
      py::arg("voxel_mm") = defaults.fusion.grid.voxel_size_mm,
      py::arg("truncation_mm") = defaults.fusion.integration.truncation_mm, py::arg("kappa") = defaults.fusion.psdf.kappa,
      py::arg("ray_stride_px") = defaults.plan.utility.ray_stride_px, py::arg("match_model") = py::none(),
      py::arg("min_tau_mm") = defaults.fusion.psdf.min_tau_mm,  // last: positional callers keep their meaning
      "Plans the next best views of a ROBI scene folder (its captured views are the candidates): greedy by the "
      "PSDF's expected information gain weighted by the match model, fusing each chosen view. Returns the plan "
      "as `binfuse nbv --out` writes it (steps: view, predicted_bits, realised_bits, ...) with 'mesh': the PSDF "
      "mesh of the chosen views (binfuse.Mesh).");
}

}  // namespace binfuse::python
