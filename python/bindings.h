// The `binfuse` Python module (issue 14): shared helpers of the binding files. Arrays cross the
// boundary without copies: inputs must already be float32 (uint8 for stereo images) C-contiguous
// numpy arrays of the right shape, else binfuse.Error says so; outputs share the C++ buffers.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "binfuse/core/image.h"
#include "binfuse/core/mesh.h"
#include "binfuse/core/pose.h"
#include "binfuse/fusion/observation.h"

namespace binfuse::python {

namespace py = pybind11;

// A float32 view (no copy) of a 2-D numpy array. Throws binfuse::Error naming `name` unless obj is a
// numpy array of dtype float32 (native byte order), 2-D, C-contiguous and aligned, and (when rows
// >= 0) of shape (rows, cols). The array must outlive the view (the caller holds it).
FloatImage float_image_view(const py::handle& obj, const std::string& name, int rows = -1, int cols = -1);
// The same for uint8 images (stereo pattern pairs).
GrayImage gray_image_view(const py::handle& obj, const std::string& name, int rows = -1, int cols = -1);
// None: an empty image (the map is left out); else float_image_view(obj, name, rows, cols).
FloatImage optional_float_image_view(const py::object& obj, const std::string& name, int rows, int cols);
// The arrays of one depth frame, views checked against the camera's size (float_image_view,
// pose_from_array): depth_mm, T_world_camera, and the optional sigma_mm / inlier_probability maps
// (None: empty), each error naming its argument.
struct FrameViews {
  FloatImage depth_mm, sigma_mm, inlier_probability;
  Pose T_world_camera = Pose::Identity();
};
FrameViews frame_views(const py::object& depth_mm, const Camera& camera, const py::object& T_world_camera,
                       const py::object& sigma_mm, const py::object& inlier_probability);
// An active stereo frame of views (no copy) checked against the rig's left camera: float32 depth_mm,
// uint8 left / right, T_world_camera.
fusion::StereoFrame stereo_frame_view(const py::object& depth_mm, const py::object& left, const py::object& right,
                                      const StereoRig& rig, const py::object& T_world_camera, const std::string& name);
// The Python type name of obj ("list", "ndarray"), for error messages.
std::string python_type_name(const py::handle& obj);
// A 4x4 rigid transform (any numeric dtype; 16 numbers, so this one is copied). Throws
// binfuse::Error naming `name` for another shape, a non-finite entry or a non-rigid matrix. The
// matrix is used as given (no re-orthonormalisation), so poses round-trip bit for bit.
Pose pose_from_array(const py::handle& obj, const std::string& name);
py::array_t<double> pose_to_array(const Pose& pose);
// A numpy array over the image's buffer (reference-counted, no copy). An image that does not own
// its buffer (a view of a numpy array) is copied.
py::array_t<float> image_to_array(const FloatImage& image);
py::array_t<uint8_t> image_to_array(const GrayImage& image);

// An observation whose maps may be views of numpy arrays: the owners keep those arrays alive (and are
// what the Python properties return).
struct PyObservation {
  fusion::Observation obs;
  py::object depth_owner, sigma_owner, pi_owner;
};

// (n, 3) float32 C-contiguous points (mm) copied into the library's point type (the one copy a
// PointCloud needs). Throws binfuse::Error naming `name` for another dtype, shape or layout, no
// points, a non-finite coordinate, or (when rows >= 0) another number of rows.
std::vector<Eigen::Vector3f> points_from_array(const py::handle& obj, const std::string& name, py::ssize_t rows = -1);

// binfuse.Mesh: shared, so that the numpy arrays over its buffers keep it alive.
struct PyMesh {
  std::shared_ptr<Mesh> mesh;
};

void bind_core(py::module_& m);    // Error, Camera, StereoRig
void bind_stereo(py::module_& m);  // confidence, geometric_sigma, Observation and its builders
void bind_fusion(py::module_& m);  // Mesh, TsdfVolume, PsdfVolume
void bind_io(py::module_& m);      // read_robi_scene
void bind_eval(py::module_& m);    // simulate, PpfModel, detect, evaluate_mesh
void bind_nbv(py::module_& m);     // plan_views

}  // namespace binfuse::python
