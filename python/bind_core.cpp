// binfuse.Error, binfuse.Camera, binfuse.StereoRig.
#include <pybind11/operators.h>

#include <sstream>

#include "binfuse/core/camera.h"
#include "binfuse/core/error.h"
#include "binfuse/core/stereo_rig.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

PyObject* g_error_type = nullptr;  // binfuse.Error (lives as long as the interpreter)

std::string camera_repr(const Camera& c) {
  std::ostringstream s;
  s.precision(10);
  s << "Camera(width=" << c.width << ", height=" << c.height << ", fx=" << c.fx << ", fy=" << c.fy
    << ", cx=" << c.cx << ", cy=" << c.cy << ")";
  return s.str();
}

}  // namespace

void bind_core(py::module_& m) {
  g_error_type = PyErr_NewExceptionWithDoc(
      "binfuse.Error",
      "The library's error: str(e) names what went wrong, where (file, parameter or array) and how to fix it; "
      "e.problem, e.where and e.fix hold the three parts.",
      PyExc_RuntimeError, nullptr);
  if (g_error_type == nullptr) throw py::error_already_set();
  m.add_object("Error", py::handle(g_error_type));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      py::object type = py::reinterpret_borrow<py::object>(g_error_type);
      py::object instance = type(e.what());
      instance.attr("problem") = e.problem();
      instance.attr("where") = e.where();
      instance.attr("fix") = e.fix();
      PyErr_SetObject(g_error_type, instance.ptr());
    }
  });

  py::class_<Camera>(m, "Camera", "Pinhole camera (OpenCV convention: x right, y down, z forward; pixels)")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy) {
             Camera c;
             c.width = width, c.height = height, c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
             c.validate("Camera");
             return c;
           }),
           py::kw_only(), py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"),
           py::arg("cy"))
      .def_readonly("width", &Camera::width)
      .def_readonly("height", &Camera::height)
      .def_readonly("fx", &Camera::fx)
      .def_readonly("fy", &Camera::fy)
      .def_readonly("cx", &Camera::cx)
      .def_readonly("cy", &Camera::cy)
      .def("scaled", &Camera::scaled, py::arg("factor"), "The camera of the image resized by `factor`.")
      .def(py::self == py::self)
      .def("__repr__", &camera_repr);

  const StereoRig defaults;
  py::class_<StereoRig>(m, "StereoRig",
                        "Rectified stereo rig (SPEC §2.1); the depth maps belong to the left camera.")
      .def(py::init([](const Camera& left, const Camera& right, double baseline_mm, double depth_unit_mm,
                       double disparity_shift) {
             StereoRig r;
             r.left = left, r.right = right, r.baseline_mm = baseline_mm, r.depth_unit_mm = depth_unit_mm;
             r.disparity_shift = disparity_shift;
             r.validate("StereoRig");
             return r;
           }),
           py::arg("left"), py::arg("right"), py::kw_only(), py::arg("baseline_mm") = defaults.baseline_mm,
           py::arg("depth_unit_mm") = defaults.depth_unit_mm, py::arg("disparity_shift") = defaults.disparity_shift)
      .def_static("ensenso_default", &StereoRig::ensenso_default, "The built-in Ensenso rig (1280x1024).")
      .def("scaled", &StereoRig::scaled, py::arg("factor"))
      .def_readonly("left", &StereoRig::left)
      .def_readonly("right", &StereoRig::right)
      .def_readonly("baseline_mm", &StereoRig::baseline_mm)
      .def_readonly("depth_unit_mm", &StereoRig::depth_unit_mm)
      .def_readonly("disparity_shift", &StereoRig::disparity_shift)
      .def("__repr__", [](const StereoRig& r) {
        return "StereoRig(" + camera_repr(r.left) + ", " + camera_repr(r.right) +
               ", baseline_mm=" + std::to_string(r.baseline_mm) + ")";
      });
}

}  // namespace binfuse::python
