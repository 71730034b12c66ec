// binfuse.confidence, binfuse.geometric_sigma, binfuse.Observation and its builders
// (fusion/observation.h: the push-style observation of one frame).
#include <pybind11/stl.h>

#include "binfuse/core/error.h"
#include "binfuse/geometry/geometric_uncertainty.h"
#include "binfuse/stereo/inlier_model.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

stereo::InlierModel inlier_model(const std::string& path) {
  return path.empty() ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(path);
}

py::object optional_array(const FloatImage& image) {
  return image.empty() ? py::none() : py::object(image_to_array(image));
}

}  // namespace

void bind_stereo(py::module_& m) {
  m.def(
      "geometric_sigma",
      [](const py::object& depth_mm, const Camera& camera) {
        const FloatImage depth = float_image_view(depth_mm, "depth_mm", camera.height, camera.width);
        FloatImage sigma;
        {
          py::gil_scoped_release nogil;
          camera.validate("camera");
          sigma = geometry::geometric_uncertainty(depth, camera, fusion::ObservationConfig{}.geometry).sigma_mm;
        }
        return image_to_array(sigma);
      },
      py::arg("depth_mm"), py::arg("camera"),
      "Geometric sigma (SPEC §5, mm, along the optical axis) of a float32 depth map in mm: the map the PSDF "
      "uses for tau; 0 / NaN where there is no estimate.");

  m.def(
      "confidence",
      [](const py::object& left, const py::object& right, const py::object& depth_mm, const StereoRig& rig,
         const std::string& model_path) {
        const int h = rig.left.height, w = rig.left.width;
        const FloatImage depth = float_image_view(depth_mm, "depth_mm", h, w);
        const GrayImage l = gray_image_view(left, "left", h, w), r = gray_image_view(right, "right", h, w);
        fusion::InlierMaps maps;
        {
          py::gil_scoped_release nogil;
          rig.validate("rig");
          maps = fusion::inlier_maps_from_stereo(depth, l, r, rig, inlier_model(model_path),
                                                 fusion::ObservationConfig{}.confidence, "confidence");
        }
        if (maps.confidence.empty()) maps.confidence = FloatImage(depth.size(), std::nanf(""));
        return py::make_tuple(image_to_array(maps.confidence), image_to_array(maps.inlier_probability));
      },
      py::arg("left"), py::arg("right"), py::arg("depth_mm"), py::arg("rig"), py::kw_only(),
      py::arg("inlier_model") = "",
      "Photometric confidence C (SPEC §3) of a depth map (float32, mm, left camera) from its uint8 stereo pattern "
      "pair, and the inlier probability pi (SPEC §4) from the inlier model (default: the built-in one, else a "
      "JSON file of train-inlier-model). Returns (confidence, inlier_probability), NaN where undefined.");

  py::class_<PyObservation>(m, "Observation",
                            "One frame ready for fusion: depth, camera, pose and the PSDF's sigma / pi maps.")
      .def_property_readonly("name", [](const PyObservation& o) { return o.obs.name; })
      .def_property_readonly("camera", [](const PyObservation& o) { return o.obs.camera; })
      .def_property_readonly("T_world_camera", [](const PyObservation& o) { return pose_to_array(o.obs.T_world_camera); })
      .def_property_readonly("depth_mm",
                             [](const PyObservation& o) -> py::object {
                               return o.depth_owner ? o.depth_owner : optional_array(o.obs.depth_mm);
                             })
      .def_property_readonly("sigma_mm",
                             [](const PyObservation& o) -> py::object {
                               return o.sigma_owner ? o.sigma_owner : optional_array(o.obs.sigma_mm);
                             })
      .def_property_readonly("inlier_probability",
                             [](const PyObservation& o) -> py::object {
                               return o.pi_owner ? o.pi_owner : optional_array(o.obs.inlier_probability);
                             })
      .def_property_readonly("confidence", [](const PyObservation& o) { return optional_array(o.obs.confidence); });

  m.def(
      "observe",
      [](const py::object& depth_mm, const Camera& camera, const py::object& T_world_camera, const py::object& sigma_mm,
         const py::object& inlier_probability, const std::string& name) {
        PyObservation o;
        const FrameViews f = frame_views(depth_mm, camera, T_world_camera, sigma_mm, inlier_probability);
        o.depth_owner = depth_mm;
        {
          py::gil_scoped_release nogil;
          o.obs = fusion::build_observation(name, f.depth_mm, camera, f.T_world_camera, f.sigma_mm,
                                            f.inlier_probability);
        }
        // Given maps stay views of the caller's arrays, kept alive by the observation.
        if (!sigma_mm.is_none()) o.sigma_owner = sigma_mm;
        if (!inlier_probability.is_none()) o.pi_owner = inlier_probability;
        return o;
      },
      py::arg("depth_mm"), py::arg("camera"), py::arg("T_world_camera"), py::kw_only(), py::arg("sigma_mm") = py::none(),
      py::arg("inlier_probability") = py::none(), py::arg("name") = "",
      "An Observation from a float32 depth map (mm) with ready-made maps; sigma_mm=None computes the geometric "
      "sigma. The observation refers to the given arrays (no copy): do not change them before integrating it.");

  m.def(
      "observe_stereo",
      [](const py::object& depth_mm, const py::object& left, const py::object& right, const StereoRig& rig,
         const py::object& T_world_camera, const std::string& name, const std::string& model_path) {
        const fusion::StereoFrame frame = stereo_frame_view(depth_mm, left, right, rig, T_world_camera, name);
        PyObservation o;
        o.depth_owner = depth_mm;
        {
          py::gil_scoped_release nogil;
          o.obs = fusion::build_observation(frame, rig, inlier_model(model_path));
        }
        return o;
      },
      py::arg("depth_mm"), py::arg("left"), py::arg("right"), py::arg("rig"), py::arg("T_world_camera"),
      py::kw_only(), py::arg("name") = "", py::arg("inlier_model") = "",
      "An Observation of an active stereo frame: confidence and pi from the uint8 pattern pair, geometric sigma "
      "from the float32 depth map (mm, left camera). The observation refers to depth_mm (no copy).");
}

}  // namespace binfuse::python
