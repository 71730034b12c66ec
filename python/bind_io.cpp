// binfuse.read_robi_scene: a ROBI scene folder (SPEC §2.1) read into numpy arrays, view by view.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "binfuse/core/error.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/robi.h"
#include "binfuse/stereo/inlier_model.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

size_t checked_view(const io::RobiScene& s, long view) {
  require(view >= 0 && static_cast<size_t>(view) < s.views.size(),
          "view " + std::to_string(view) + " is out of range (the scene has " + std::to_string(s.views.size()) +
              " views)",
          s.scene_dir.string(), "use 0 <= view < len(scene)");
  return static_cast<size_t>(view);
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<io::RobiScene>(m, "RobiScene", "A ROBI scene folder; images are read on demand.")
      .def_property_readonly("scene_dir", [](const io::RobiScene& s) { return s.scene_dir; })
      .def_property_readonly("object_name", [](const io::RobiScene& s) { return s.object_name; })
      .def_readonly("rig", &io::RobiScene::rig)
      .def_property_readonly("camera", [](const io::RobiScene& s) { return s.rig.left; })
      .def_property_readonly("view_names",
                             [](const io::RobiScene& s) {
                               std::vector<std::string> names;
                               for (const auto& v : s.views) names.push_back(v.name);
                               return names;
                             })
      .def_property_readonly("objects",
                             [](const io::RobiScene& s) {
                               py::dict d;
                               for (const auto& [name, pose] : s.objects) d[py::str(name)] = pose_to_array(pose);
                               return d;
                             },
                             "ground-truth object poses T_world_object (4x4, mm)")
      .def("__len__", [](const io::RobiScene& s) { return s.views.size(); })
      .def(
          "pose", [](const io::RobiScene& s, long v) { return pose_to_array(s.views[checked_view(s, v)].T_world_camera); },
          py::arg("view"), "T_world_camera of the view's left camera (4x4, mm)")
      .def(
          "load_depth",
          [](const io::RobiScene& s, long v) {
            const size_t view = checked_view(s, v);
            DepthImage d;
            {
              py::gil_scoped_release nogil;
              d = s.load_depth(view);
            }
            return image_to_array(d);
          },
          py::arg("view"), "the view's depth map, float32 mm (0 = no depth)")
      .def(
          "load_pattern_pair",
          [](const io::RobiScene& s, long v) {
            const size_t view = checked_view(s, v);
            std::pair<GrayImage, GrayImage> p;
            {
              py::gil_scoped_release nogil;
              p = s.load_pattern_pair(view);
            }
            return py::make_tuple(image_to_array(p.first), image_to_array(p.second));
          },
          py::arg("view"), "the view's StereoPattern pair (left, right), uint8")
      .def(
          "observation",
          [](const io::RobiScene& s, long v, const std::string& model) {
            const size_t view = checked_view(s, v);
            PyObservation o;
            {
              py::gil_scoped_release nogil;
              o.obs = fusion::build_observation(
                  s, view, model.empty() ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(model));
            }
            return o;
          },
          py::arg("view"), py::kw_only(), py::arg("inlier_model") = "",
          "the view's Observation as the CLI builds it (confidence, pi, geometric sigma)");

  py::class_<io::DepthSequence>(m, "DepthSequence",
                                 "Depth frames of a ROBI scene or a frame manifest (.json), as `binfuse fuse` reads them.")
      .def_property_readonly("camera", &io::DepthSequence::camera)
      .def_property_readonly("description", &io::DepthSequence::description)
      .def("__len__", &io::DepthSequence::size)
      .def(
          "load",
          [](const io::DepthSequence& s, long i) {
            require(i >= 0 && static_cast<size_t>(i) < s.size(),
                    "frame " + std::to_string(i) + " is out of range (" + std::to_string(s.size()) + " frames)",
                    s.description(), "use 0 <= frame < len(sequence)");
            io::DepthFrame f;
            {
              py::gil_scoped_release nogil;
              f = s.load(static_cast<size_t>(i));
            }
            return py::make_tuple(f.name, image_to_array(f.depth_mm), pose_to_array(f.T_world_camera));
          },
          py::arg("frame"), "(name, depth_mm float32 (0 = no depth), T_world_camera 4x4 mm)");
  m.def(
      "open_depth_sequence",
      [](const std::filesystem::path& input) { return io::open_depth_sequence(input); }, py::arg("input"),
      "Opens a ROBI scene folder or a frame manifest .json (depth in mm, poses in mm after the manifest's units).");

  m.def(
      "read_robi_scene",
      [](const std::filesystem::path& scene_dir, const std::optional<std::filesystem::path>& camera_dir) {
        io::RobiReadOptions options;
        options.camera_dir = camera_dir;
        return io::read_robi_scene(scene_dir, options);
      },
      py::arg("scene_dir"), py::kw_only(), py::arg("camera_dir") = py::none(),
      "Reads a ROBI scene folder (.../<Object>/Scene_<n>): views, poses, rig; images load on demand.");
}

}  // namespace binfuse::python
