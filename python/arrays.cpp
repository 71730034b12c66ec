// Array checks and conversions at the Python boundary (bindings.h).
#include <climits>
#include <cstdint>
#include <cstring>

#include "binfuse/core/error.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// obj as a numpy array; else an Error naming `name`: "got a <type>, not a numpy array<needs>".
py::array require_array(const py::handle& obj, const std::string& name, const std::string& needs,
                        const std::string& fix) {
  if (!py::isinstance<py::array>(obj))
    throw Error("got a " + python_type_name(obj) + ", not a numpy array" + needs, name, fix);
  return py::reinterpret_borrow<py::array>(obj);
}

// The array's dtype is T in native byte order; else an Error "... binfuse needs <needs>".
template <typename T>
void require_dtype(const py::array& a, const std::string& name, const std::string& needs, const std::string& fix) {
  if (!py::array_t<T>::check_(a))
    throw Error("the array has dtype " + std::string(py::str(a.dtype())) + "; binfuse needs " + needs, name, fix);
}

// The array is C-contiguous and aligned for T (what a view without a copy needs).
template <typename T>
void require_c_contiguous(const py::array& a, const std::string& name, const std::string& needs,
                          const std::string& fix) {
  if (!(a.flags() & py::array::c_style) || reinterpret_cast<std::uintptr_t>(a.data()) % alignof(T) != 0)
    throw Error("the array is not C-contiguous (a slice, a transpose or a Fortran-order array)" + needs, name, fix);
}

// The checks shared by float32 and uint8 images; returns the array.
template <typename T>
py::array checked_image(const py::handle& obj, const std::string& name, const char* dtype, int rows, int cols) {
  const std::string fix = "convert it once with np.ascontiguousarray(" + name + ", dtype=np." + dtype +
                          "); binfuse never copies an image silently";
  const py::array a =
      require_array(obj, name, std::string(" (binfuse needs a ") + dtype + " C-contiguous 2-D array)", fix);
  require_dtype<T>(a, name, std::string(dtype) + " (native byte order), C-contiguous, 2-D", fix);
  if (a.ndim() != 2)
    throw Error("the array has shape " + shape_of(a) + "; binfuse needs a 2-D image of shape (height, width)", name,
                "pass one single-channel image (for a colour image take one channel, then np.ascontiguousarray)");
  require_c_contiguous<T>(a, name, std::string("; binfuse needs a ") + dtype + " C-contiguous array and does not copy it",
                          fix);
  if (a.shape(0) == 0 || a.shape(1) == 0 || a.shape(0) > INT_MAX || a.shape(1) > INT_MAX)
    throw Error("the array has shape " + shape_of(a) + ", which is empty or too large", name,
                "pass an image with at least one pixel");
  if (rows >= 0 && (a.shape(0) != rows || a.shape(1) != cols))
    throw Error("the array has shape " + shape_of(a) + " but the camera is " + std::to_string(cols) + "x" +
                    std::to_string(rows) + " (shape (" + std::to_string(rows) + ", " + std::to_string(cols) + "))",
                name, "use the camera that belongs to the image (or resize the image)");
  return a;
}

}  // namespace

std::string python_type_name(const py::handle& obj) {
  return std::string(py::str(py::type::handle_of(obj).attr("__name__")));
}

FloatImage float_image_view(const py::handle& obj, const std::string& name, int rows, int cols) {
  const py::array a = checked_image<float>(obj, name, "float32", rows, cols);
  return FloatImage(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                    const_cast<float*>(static_cast<const float*>(a.data())));
}

GrayImage gray_image_view(const py::handle& obj, const std::string& name, int rows, int cols) {
  const py::array a = checked_image<uint8_t>(obj, name, "uint8", rows, cols);
  return GrayImage(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                   const_cast<uint8_t*>(static_cast<const uint8_t*>(a.data())));
}

FloatImage optional_float_image_view(const py::object& obj, const std::string& name, int rows, int cols) {
  return obj.is_none() ? FloatImage() : float_image_view(obj, name, rows, cols);
}

FrameViews frame_views(const py::object& depth_mm, const Camera& camera, const py::object& T_world_camera,
                       const py::object& sigma_mm, const py::object& inlier_probability) {
  const int h = camera.height, w = camera.width;
  FrameViews f;
  f.depth_mm = float_image_view(depth_mm, "depth_mm", h, w);
  f.T_world_camera = pose_from_array(T_world_camera, "T_world_camera");
  f.sigma_mm = optional_float_image_view(sigma_mm, "sigma_mm", h, w);
  f.inlier_probability = optional_float_image_view(inlier_probability, "inlier_probability", h, w);
  return f;
}

fusion::StereoFrame stereo_frame_view(const py::object& depth_mm, const py::object& left, const py::object& right,
                                      const StereoRig& rig, const py::object& T_world_camera, const std::string& name) {
  const int h = rig.left.height, w = rig.left.width;
  fusion::StereoFrame frame;
  frame.name = name;
  frame.depth_mm = float_image_view(depth_mm, "depth_mm", h, w);
  frame.left = gray_image_view(left, "left", h, w);
  frame.right = gray_image_view(right, "right", h, w);
  frame.T_world_camera = pose_from_array(T_world_camera, "T_world_camera");
  return frame;
}

Pose pose_from_array(const py::handle& obj, const std::string& name) {
  const std::string fix = "pass a 4x4 rigid transform (numpy array, rotation orthonormal with det +1, translation "
                          "in mm, last row 0 0 0 1)";
  const py::array raw = require_array(obj, name, "", fix);
  if (raw.ndim() != 2 || raw.shape(0) != 4 || raw.shape(1) != 4)
    throw Error("the pose has shape " + shape_of(raw) + ", not (4, 4)", name, fix);
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw Error("the pose has dtype " + std::string(py::str(raw.dtype())) + ", not a real number type", name, fix);
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  if (!a) throw py::error_already_set();
  const auto v = a.unchecked<2>();
  Eigen::Matrix4d m;
  for (py::ssize_t r = 0; r < 4; ++r)
    for (py::ssize_t c = 0; c < 4; ++c) m(r, c) = v(r, c);
  require(m.allFinite(), "the pose contains a non-finite number (NaN or inf)", name, fix);
  require(is_rigid(m), "the pose is not rigid (rotation not orthonormal within 1e-4, det != 1, or last row not 0 0 0 1)",
          name, fix + "; scale and shear are not allowed, and poses are in mm");
  Pose pose = Pose::Identity();
  pose.matrix() = m;
  return pose;
}

std::vector<Eigen::Vector3f> points_from_array(const py::handle& obj, const std::string& name, py::ssize_t rows) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are read as (n, 3) float32");
  const std::string fix = "pass an (n, 3) float32 C-contiguous array in mm (np.ascontiguousarray(" + name +
                          ", dtype=np.float32)); binfuse never converts an array silently";
  const py::array a = require_array(obj, name, " (binfuse needs an (n, 3) float32 C-contiguous array)", fix);
  require_dtype<float>(a, name, "float32 (native byte order), C-contiguous, shape (n, 3)", fix);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw Error("the array has shape " + shape_of(a) + "; binfuse needs (n, 3): one x, y, z row per point", name, fix);
  require_c_contiguous<float>(a, name, "", fix);
  if (a.shape(0) == 0) throw Error("the array has no points (shape " + shape_of(a) + ")", name, "pass at least one point");
  if (rows >= 0 && a.shape(0) != rows)
    throw Error("the array has " + std::to_string(a.shape(0)) + " rows but the points have " + std::to_string(rows),
                name, "give one normal per point (the same number of rows)");
  const auto* first = static_cast<const float*>(a.data());
  std::vector<Eigen::Vector3f> points(static_cast<size_t>(a.shape(0)));
  std::memcpy(points.data()->data(), first, points.size() * sizeof(Eigen::Vector3f));
  for (size_t i = 0; i < points.size(); ++i)
    require(points[i].allFinite(), "row " + std::to_string(i) + " has a non-finite coordinate (NaN or inf)", name,
            "drop invalid points first, e.g. " + name + "[np.isfinite(" + name + ").all(axis=1)]");
  return points;
}

py::array_t<double> pose_to_array(const Pose& pose) {
  py::array_t<double> a({4, 4});
  auto v = a.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 4; ++r)
    for (py::ssize_t c = 0; c < 4; ++c) v(r, c) = pose.matrix()(r, c);
  return a;
}

namespace {
template <typename T>
py::array_t<T> share(const cv::Mat_<T>& image) {
  if (image.empty()) return py::array_t<T>(std::vector<py::ssize_t>{0, 0});
  // A header over memory it does not own (a numpy array's view) is copied: the result must not
  // dangle when that array goes away.
  auto* keep = new cv::Mat(image.u == nullptr ? cv::Mat(image.clone()) : cv::Mat(image));
  py::capsule base(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(keep->rows), static_cast<py::ssize_t>(keep->cols)},
                        {static_cast<py::ssize_t>(keep->step[0]), static_cast<py::ssize_t>(sizeof(T))},
                        keep->ptr<T>(0), base);
}
}  // namespace

py::array_t<float> image_to_array(const FloatImage& image) { return share(image); }
py::array_t<uint8_t> image_to_array(const GrayImage& image) { return share(image); }

}  // namespace binfuse::python
