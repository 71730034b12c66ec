// binfuse.Mesh, binfuse.TsdfVolume, binfuse.PsdfVolume: the fusion core (sparse grid, projective
// integrator, TSDF / PSDF policies, marching cubes, volume files) driven frame by frame. The
// defaults are those of `binfuse fuse` (fusion::MethodConfig), so the same frames give the same
// volume and mesh as the CLI.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include "binfuse/core/error.h"
#include "binfuse/core/mesh.h"
#include "binfuse/fusion/integrator.h"
#include "binfuse/fusion/marching_cubes.h"
#include "binfuse/fusion/psdf.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/fusion/tsdf.h"
#include "binfuse/fusion/volume_file.h"
#include "binfuse/fusion/volume_parameters.h"
#include "binfuse/io/ply.h"
#include "binfuse/stereo/inlier_model.h"
#include "bindings.h"

namespace binfuse::python {
namespace {

using namespace binfuse::fusion;
namespace fs = std::filesystem;

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "vertices are exported as (n, 3) float32");
static_assert(sizeof(Triangle) == 3 * sizeof(uint32_t), "triangles are exported as (n, 3) uint32");

// A std::vector handed to numpy without a copy (the capsule owns it).
template <typename T>
py::array_t<T> vector_to_array(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* keep = new std::vector<T>(std::move(values));
  py::capsule base(keep, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, keep->data(), base);
}

// (n, 3) array over a mesh buffer, kept alive by the Python mesh object.
template <typename T>
py::array rows_of_three(const py::object& self, const T* data, size_t n) {
  if (n == 0) return py::array_t<T>(std::vector<py::ssize_t>{0, 3});
  return py::array_t<T>({static_cast<py::ssize_t>(n), py::ssize_t{3}}, data, self);
}

const MethodConfig kCli;  // the CLI's defaults

py::dict stats_dict(const IntegrationStats& s) {
  py::dict d;
  d["valid_pixels"] = s.valid_pixels;
  d["touched_blocks"] = s.touched_blocks;
  d["allocated_blocks"] = s.allocated_blocks;
  d["updated_voxels"] = s.updated_voxels;
  return d;
}

IntegrationConfig integration_config(double truncation_mm, double depth_min_mm, double depth_max_mm) {
  IntegrationConfig c = kCli.integration;
  c.truncation_mm = truncation_mm;
  c.depth_min_mm = depth_min_mm;
  c.depth_max_mm = depth_max_mm;
  c.validate();
  return c;
}

// A load's keyword for an update setting: None keeps `value` (the volume's recorded setting, or the
// default); a given value is used when the file records none, and refused when it records another.
void resumed_value(const std::string& key, const std::optional<double>& asked, const VolumeParameters& recorded,
                   double& value, const fs::path& file) {
  if (!asked) return;
  require(!recorded.count(key) || *asked == value,
          fmt::format("{} = {} differs from the loaded volume's {} (the views fused into {} so far used it)", key,
                      *asked, value, file.string()),
          key, "leave " + key + " out (None) when loading a volume");
  value = *asked;
}

// A voxel some view has updated (what observed_voxels and voxels report).
bool observed(const TsdfVoxel& v) { return v.weight > 0.0f; }
bool observed(const PsdfVoxel& v) { return v.count > 0; }

// The grid, its integration settings and a lock (integrate / extract run without the GIL, so two
// Python threads may call into one volume at once).
template <typename Voxel>
class Volume {
 public:
  Volume(const GridConfig& grid, const IntegrationConfig& integration) : integration_(integration) {
    grid_.emplace(grid);
  }
  Volume(SparseGrid<Voxel>&& grid, const IntegrationConfig& integration) : integration_(integration) {
    grid_.emplace(std::move(grid));
  }
  size_t num_blocks() const {
    std::lock_guard lock(mutex_);
    return grid_->num_blocks();
  }
  size_t num_voxels() const {
    std::lock_guard lock(mutex_);
    return grid_->num_voxels();
  }
  size_t memory_bytes() const {
    std::lock_guard lock(mutex_);
    return grid_->memory_bytes();
  }
  size_t observed_voxels() const {
    std::lock_guard lock(mutex_);
    size_t n = 0;
    for_each_observed([&](uint32_t, uint32_t, const Eigen::Vector3f&, const Voxel&) { ++n; });
    return n;
  }
  double voxel_mm() const { return grid_->config().voxel_size_mm; }
  int block_size() const { return grid_->block_size(); }
  double truncation_mm() const { return integration_.truncation_mm; }

 protected:
  // Calls fn(slot, local, centre, voxel) for every observed voxel, in block slot order (the caller
  // holds the lock).
  template <typename Fn>
  void for_each_observed(Fn&& fn) const {
    for_each_voxel(*grid_, [](const Voxel& v) { return observed(v); }, fn);
  }
  void save(const fs::path& path, const std::string& method, const VolumeParameters& parameters) const {
    py::gil_scoped_release nogil;
    std::lock_guard lock(mutex_);
    save_volume(path, *grid_, method, integration_.truncation_mm, parameters);
  }

  mutable std::mutex mutex_;
  std::optional<SparseGrid<Voxel>> grid_;
  IntegrationConfig integration_;
};

py::object make_mesh(Mesh&& mesh) {
  PyMesh m{std::make_shared<Mesh>(std::move(mesh))};
  return py::cast(std::move(m));
}

class TsdfVolume : public Volume<TsdfVoxel> {
 public:
  TsdfVolume(const GridConfig& grid, const IntegrationConfig& integration, const TsdfConfig& tsdf, double min_weight)
      : Volume(grid, integration), tsdf_(tsdf), policy_(tsdf) {
    set_min_weight(min_weight);
  }
  TsdfVolume(SparseGrid<TsdfVoxel>&& grid, const IntegrationConfig& integration, const TsdfConfig& tsdf,
             double min_weight)
      : Volume(std::move(grid), integration), tsdf_(tsdf), policy_(tsdf) {
    set_min_weight(min_weight);
  }
  void set_min_weight(double w) {
    require(std::isfinite(w) && w >= 1.0, "min_weight must be >= 1, got " + std::to_string(w), "min_weight",
            "use 1 (TSDF) or W_thr (TSDF w/ W_thr, the paper's 3)");
    min_weight_ = w;
  }
  double min_weight() const { return min_weight_; }
  double max_weight() const { return tsdf_.max_weight; }

  py::dict integrate(const py::object& depth_mm, const Camera& camera, const py::object& T_world_camera,
                     const py::object& sigma_mm, const py::object& inlier_probability) {
    require(sigma_mm.is_none() && inlier_probability.is_none(), "a TSDF volume takes no sigma or inlier probability",
            "TsdfVolume.integrate", "fuse them with a PsdfVolume, or leave sigma_mm and inlier_probability None");
    const FloatImage depth = float_image_view(depth_mm, "depth_mm", camera.height, camera.width);
    const Pose pose = pose_from_array(T_world_camera, "T_world_camera");
    IntegrationStats s;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      s = fusion::integrate(*grid_, depth, camera, pose, integration_, policy_);
    }
    return stats_dict(s);
  }
  py::dict integrate_observation(const PyObservation& o) {
    IntegrationStats s;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      s = fusion::integrate(*grid_, o.obs.depth_mm, o.obs.camera, o.obs.T_world_camera, integration_, policy_);
    }
    return stats_dict(s);
  }
  py::object extract_mesh(std::optional<double> min_weight, bool normals) const {
    const double w = min_weight.value_or(min_weight_);
    require(std::isfinite(w) && w >= 1.0, "min_weight must be >= 1", "min_weight", "use 1 or W_thr (3)");
    Mesh mesh;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      mesh = fusion::extract_mesh(*grid_, TsdfSurface{static_cast<float>(w)}, MeshingConfig{normals});
    }
    return make_mesh(std::move(mesh));
  }
  py::dict voxels() const {
    std::vector<float> centres, sdf, weight;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      for_each_observed([&](uint32_t, uint32_t, const Eigen::Vector3f& c, const TsdfVoxel& v) {
        centres.insert(centres.end(), {c.x(), c.y(), c.z()});
        sdf.push_back(v.sdf);
        weight.push_back(v.weight);
      });
    }
    const auto n = static_cast<py::ssize_t>(sdf.size());
    py::dict d;
    d["centres"] = vector_to_array(std::move(centres), {n, 3});
    d["sdf"] = vector_to_array(std::move(sdf), {n});
    d["weight"] = vector_to_array(std::move(weight), {n});
    return d;
  }
  void save(const fs::path& path) const {
    Volume::save(path, "tsdf", volume_parameters(FusionMethod::Tsdf, integration_, tsdf_, kCli.psdf));
  }

 private:

  TsdfConfig tsdf_;
  TsdfPolicy policy_;
  double min_weight_ = 1.0;
};

class PsdfVolume : public Volume<PsdfVoxel> {
 public:
  PsdfVolume(const GridConfig& grid, const IntegrationConfig& integration, const std::string& variant, double kappa,
             double constant_tau_mm, double min_tau_mm, double sigma_threshold_mm, double inlier_threshold,
             const std::string& model)
      : Volume(grid, integration) {
    configure(variant, kappa, constant_tau_mm, min_tau_mm, sigma_threshold_mm, inlier_threshold, model);
  }
  // A loaded volume: every PSDF parameter given (the file's recorded ones over the defaults).
  PsdfVolume(SparseGrid<PsdfVoxel>&& grid, const IntegrationConfig& integration, const std::string& variant,
             const PsdfParams& params, double sigma_threshold_mm, double inlier_threshold, const std::string& model)
      : Volume(std::move(grid), integration) {
    configure(variant, params, sigma_threshold_mm, inlier_threshold, model);
  }
  const std::string& variant() const { return method_; }
  double kappa() const { return psdf_.kappa; }
  double min_tau_mm() const { return psdf_.min_tau_mm; }
  double sigma_threshold_mm() const { return sigma_threshold_mm_; }
  double inlier_threshold() const { return inlier_threshold_; }

  py::dict integrate(const py::object& depth_mm, const Camera& camera, const py::object& T_world_camera,
                     const py::object& sigma_mm, const py::object& inlier_probability, const std::string& name) {
    const FrameViews f = frame_views(depth_mm, camera, T_world_camera, sigma_mm, inlier_probability);
    require(!f.inlier_probability.empty() || psdf_.variant == PsdfVariant::ConstantPi,
            "inlier_probability is None, but the " + method_ + " method weighs every pixel by its pi",
            "PsdfVolume.integrate",
            "pass pi (binfuse.confidence(left, right, depth_mm, rig)[1]), call integrate_stereo with the pattern "
            "pair, or use variant='psdf-const-pi'");
    IntegrationStats s;
    {
      py::gil_scoped_release nogil;
      const Observation obs =
          build_observation(name, f.depth_mm, camera, f.T_world_camera, f.sigma_mm, f.inlier_probability);
      s = integrate_locked(obs);
    }
    return stats_dict(s);
  }
  py::dict integrate_stereo(const py::object& depth_mm, const py::object& left, const py::object& right,
                            const StereoRig& rig, const py::object& T_world_camera, const std::string& name) {
    const StereoFrame frame = stereo_frame_view(depth_mm, left, right, rig, T_world_camera, name);
    IntegrationStats s;
    {
      py::gil_scoped_release nogil;
      const Observation obs = build_observation(frame, rig, model_);
      s = integrate_locked(obs);
    }
    return stats_dict(s);
  }
  py::dict integrate_observation(const PyObservation& o) {
    IntegrationStats s;
    {
      py::gil_scoped_release nogil;
      s = integrate_locked(o.obs);
    }
    return stats_dict(s);
  }
  py::object extract_mesh(std::optional<double> sigma_threshold_mm, std::optional<double> inlier_threshold,
                          bool normals) const {
    const double st = sigma_threshold_mm.value_or(sigma_threshold_mm_), it = inlier_threshold.value_or(inlier_threshold_);
    check_gate(st, it);
    Mesh mesh;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      mesh = fusion::extract_mesh(*grid_, PsdfSurface{static_cast<float>(st), static_cast<float>(it)},
                                  MeshingConfig{normals});
    }
    return make_mesh(std::move(mesh));
  }
  py::dict voxels() const {
    std::vector<float> centres, mu, sigma, pi;
    std::vector<uint32_t> count;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lock(mutex_);
      for_each_observed([&](uint32_t, uint32_t, const Eigen::Vector3f& c, const PsdfVoxel& v) {
        centres.insert(centres.end(), {c.x(), c.y(), c.z()});
        mu.push_back(v.mu);
        sigma.push_back(std::sqrt(v.sigma2));
        pi.push_back(v.a / (v.a + v.b));
        count.push_back(v.count);
      });
    }
    const auto n = static_cast<py::ssize_t>(mu.size());
    py::dict d;
    d["centres"] = vector_to_array(std::move(centres), {n, 3});
    d["mu"] = vector_to_array(std::move(mu), {n});
    d["sigma"] = vector_to_array(std::move(sigma), {n});
    d["inlier_probability"] = vector_to_array(std::move(pi), {n});
    d["count"] = vector_to_array(std::move(count), {n});
    return d;
  }
  void save(const fs::path& path) const {
    Volume::save(path, method_,
                 volume_parameters(fusion_method_from_string(method_, "variant"), integration_, kCli.tsdf, psdf_));
  }

 private:
  static void check_gate(double sigma_threshold_mm, double inlier_threshold) {
    require(std::isfinite(sigma_threshold_mm) && sigma_threshold_mm > 0.0, "sigma_threshold_mm must be positive",
            "sigma_threshold_mm", "use e.g. 0.5 (mm)");
    require(inlier_threshold >= 0.0 && inlier_threshold < 1.0, "inlier_threshold must be in [0, 1)",
            "inlier_threshold", "use e.g. 0.3");
  }
  void configure(const std::string& variant, double kappa, double constant_tau_mm, double min_tau_mm,
                 double sigma_threshold_mm, double inlier_threshold, const std::string& model) {
    PsdfParams params = kCli.psdf;
    params.kappa = kappa;
    params.constant_tau_mm = constant_tau_mm;
    params.min_tau_mm = min_tau_mm;
    configure(variant, params, sigma_threshold_mm, inlier_threshold, model);
  }
  void configure(const std::string& variant, const PsdfParams& params, double sigma_threshold_mm,
                 double inlier_threshold, const std::string& model) {
    method_ = variant;
    static_cast<PsdfParams&>(psdf_) = params;
    psdf_.variant = parse_psdf_variant(variant);
    psdf_.truncation_mm = integration_.truncation_mm;
    psdf_.validate();
    check_gate(sigma_threshold_mm, inlier_threshold);
    sigma_threshold_mm_ = sigma_threshold_mm;
    inlier_threshold_ = inlier_threshold;
    model_ = model.empty() ? stereo::InlierModel::builtin_default() : stereo::InlierModel::load(model);
  }
  // Without the GIL: validates the observation, then fuses it under the volume's lock.
  IntegrationStats integrate_locked(const Observation& obs) {
    obs.validate(obs.name.empty() ? method_ : obs.name);
    std::lock_guard lock(mutex_);
    const PsdfPolicy policy(psdf_, obs.sigma_mm, obs.inlier_probability);
    return fusion::integrate(*grid_, obs.depth_mm, obs.camera, obs.T_world_camera, integration_, policy);
  }

  std::string method_ = "psdf";
  PsdfConfig psdf_;
  double sigma_threshold_mm_ = 0.5, inlier_threshold_ = 0.3;
  stereo::InlierModel model_;
};

// Common properties of both volume classes.
template <typename V, typename C>
void bind_volume_common(C& c) {
  c.def_property_readonly("voxel_mm", &V::voxel_mm)
      .def_property_readonly("truncation_mm", &V::truncation_mm)
      .def_property_readonly("block_size", &V::block_size)
      .def_property_readonly("num_blocks", &V::num_blocks, "allocated voxel blocks")
      .def_property_readonly("num_voxels", &V::num_voxels, "allocated voxels (num_blocks x block_size^3)")
      .def_property_readonly("observed_voxels", &V::observed_voxels, "voxels with at least one observation")
      .def_property_readonly("memory_bytes", &V::memory_bytes)
      .def("voxels", &V::voxels, "The observed voxels as numpy arrays (centres (n, 3) in mm and the voxel fields).")
      .def("save", &V::save, py::arg("path"), "Saves the volume (the CLI's --save-volume format).");
}

}  // namespace

void bind_fusion(py::module_& m) {
  py::class_<PyMesh>(m, "Mesh", "Triangle mesh in mm; the arrays share the mesh's buffers.")
      .def_property_readonly("vertices",
                             [](const py::object& self) {
                               const auto& mesh = *self.cast<const PyMesh&>().mesh;
                               return rows_of_three(self, mesh.vertices.empty() ? nullptr : mesh.vertices[0].data(),
                                                    mesh.vertices.size());
                             })
      .def_property_readonly("normals",
                             [](const py::object& self) {
                               const auto& mesh = *self.cast<const PyMesh&>().mesh;
                               return rows_of_three(self, mesh.normals.empty() ? nullptr : mesh.normals[0].data(),
                                                    mesh.normals.size());
                             })
      .def_property_readonly("triangles",
                             [](const py::object& self) {
                               const auto& mesh = *self.cast<const PyMesh&>().mesh;
                               return rows_of_three(self, mesh.triangles.empty() ? nullptr : mesh.triangles[0].data(),
                                                    mesh.triangles.size());
                             })
      .def_property_readonly("attributes",
                             [](const py::object& self) {
                               const auto& mesh = *self.cast<const PyMesh&>().mesh;
                               py::dict d;
                               for (const auto& [name, values] : mesh.vertex_attributes)
                                 d[py::str(name)] = py::array_t<float>({static_cast<py::ssize_t>(values.size())},
                                                                       values.data(), self);
                               return d;
                             },
                             "per-vertex attributes: TSDF 'weight'; PSDF 'sigma', 'inlier_probability'")
      .def_property_readonly("num_vertices", [](const PyMesh& p) { return p.mesh->num_vertices(); })
      .def_property_readonly("num_triangles", [](const PyMesh& p) { return p.mesh->num_triangles(); })
      .def("surface_area", [](const PyMesh& p) { return p.mesh->surface_area(); }, "mm^2")
      .def(
          "save_ply",
          [](const PyMesh& p, const fs::path& path) {
            py::gil_scoped_release nogil;
            io::write_ply(path, *p.mesh);
          },
          py::arg("path"), "Writes a binary PLY (the CLI's format).")
      .def_static(
          "load_ply",
          [](const fs::path& path) {
            auto mesh = std::make_shared<Mesh>();
            {
              py::gil_scoped_release nogil;
              *mesh = io::read_ply_mesh(path);
            }
            return PyMesh{mesh};
          },
          py::arg("path"), "Reads a PLY mesh (vertices, faces, normals, per-vertex attributes).");

  const double inf = std::numeric_limits<double>::infinity();
  py::class_<TsdfVolume> tsdf(m, "TsdfVolume",
                              "TSDF fusion (SPEC §6): uniform weights, running mean of the projective SDF.");
  tsdf.def(py::init([](double voxel_mm, double truncation_mm, int block_size, double depth_min_mm, double depth_max_mm,
                       double max_weight, double min_weight) {
             GridConfig g{voxel_mm, block_size};
             g.validate();
             TsdfConfig t = kCli.tsdf;
             t.max_weight = max_weight;
             require(std::isfinite(max_weight) && max_weight >= 0.0, "max_weight must be >= 0 (0 = no cap)",
                     "max_weight", "leave it at 0 for the plain running mean");
             const IntegrationConfig integration = integration_config(truncation_mm, depth_min_mm, depth_max_mm);
             validate_truncation_band(truncation_mm, voxel_mm);  // what binfuse fuse refuses (F11)
             return std::make_unique<TsdfVolume>(g, integration, t, min_weight);
           }),
           py::kw_only(), py::arg("voxel_mm") = kCli.grid.voxel_size_mm,
           py::arg("truncation_mm") = kCli.integration.truncation_mm, py::arg("block_size") = kCli.grid.block_size,
           py::arg("depth_min_mm") = 0.0, py::arg("depth_max_mm") = inf, py::arg("max_weight") = kCli.tsdf.max_weight,
           py::arg("min_weight") = 1.0)
      .def("integrate", &TsdfVolume::integrate, py::arg("depth_mm"), py::arg("camera"), py::arg("T_world_camera"),
           py::kw_only(), py::arg("sigma_mm") = py::none(), py::arg("inlier_probability") = py::none(),
           "Fuses one float32 C-contiguous depth map (mm, shape (height, width)) seen from the 4x4 pose "
           "T_world_camera (mm). Returns integration statistics.")
      .def("integrate_observation", &TsdfVolume::integrate_observation, py::arg("observation"))
      .def("extract_mesh", &TsdfVolume::extract_mesh, py::kw_only(), py::arg("min_weight") = py::none(),
           py::arg("normals") = true,
           "Marching cubes over voxels observed at least min_weight times (default: the volume's; W_thr = 3 gives "
           "TSDF w/ W_thr).")
      .def_static(
          "load",
          [](const fs::path& path, double depth_min_mm, double depth_max_mm, std::optional<double> max_weight,
             double min_weight) {
            VolumeHeader h;
            SparseGrid<TsdfVoxel> grid = load_volume<TsdfVoxel>(path, h);
            require(h.method == "tsdf", "the volume was fused with method '" + h.method + "', not tsdf", path.string(),
                    "load it with binfuse.PsdfVolume.load");
            IntegrationConfig integration = integration_config(h.truncation_mm, depth_min_mm, depth_max_mm);
            TsdfConfig t = kCli.tsdf;
            PsdfParams unused = kCli.psdf;
            adopt_volume_parameters(h.parameters, path.string(), integration, t, unused);
            resumed_value("max_weight", max_weight, h.parameters, t.max_weight, path);
            require(std::isfinite(t.max_weight) && t.max_weight >= 0.0, "max_weight must be >= 0 (0 = no cap)",
                    "max_weight", "leave it at 0 for the plain running mean");
            return std::make_unique<TsdfVolume>(std::move(grid), integration, t, min_weight);
          },
          py::arg("path"), py::kw_only(), py::arg("depth_min_mm") = 0.0, py::arg("depth_max_mm") = inf,
          py::arg("max_weight") = py::none(), py::arg("min_weight") = 1.0,
          "Loads a saved TSDF volume to fuse more views into it, with the update settings it records "
          "(max_weight None: the volume's; a different value is refused).")
      .def_property("min_weight", &TsdfVolume::min_weight, &TsdfVolume::set_min_weight)
      .def_property_readonly("max_weight", &TsdfVolume::max_weight);
  bind_volume_common<TsdfVolume>(tsdf);

  py::class_<PsdfVolume> psdf(m, "PsdfVolume",
                              "Probabilistic SDF fusion (SPEC §7, the paper's method): a Gaussian x Beta posterior "
                              "per voxel from each pixel's sigma and inlier probability.");
  psdf.def(py::init([](double voxel_mm, double truncation_mm, int block_size, double depth_min_mm, double depth_max_mm,
                       const std::string& variant, double kappa, double constant_tau_mm, double min_tau_mm,
                       double sigma_threshold_mm, double inlier_threshold, const std::string& inlier_model) {
             GridConfig g{voxel_mm, block_size};
             g.validate();
             const IntegrationConfig integration = integration_config(truncation_mm, depth_min_mm, depth_max_mm);
             validate_truncation_band(truncation_mm, voxel_mm);  // what binfuse fuse refuses (F11)
             return std::make_unique<PsdfVolume>(g, integration, variant, kappa, constant_tau_mm, min_tau_mm,
                                                 sigma_threshold_mm, inlier_threshold, inlier_model);
           }),
           py::kw_only(), py::arg("voxel_mm") = kCli.grid.voxel_size_mm,
           py::arg("truncation_mm") = kCli.integration.truncation_mm, py::arg("block_size") = kCli.grid.block_size,
           py::arg("depth_min_mm") = 0.0, py::arg("depth_max_mm") = inf, py::arg("variant") = "psdf",
           py::arg("kappa") = kCli.psdf.kappa, py::arg("constant_tau_mm") = kCli.psdf.constant_tau_mm,
           py::arg("min_tau_mm") = kCli.psdf.min_tau_mm, py::arg("sigma_threshold_mm") = kCli.sigma_threshold_mm,
           py::arg("inlier_threshold") = kCli.inlier_threshold, py::arg("inlier_model") = "")
      .def("integrate", &PsdfVolume::integrate, py::arg("depth_mm"), py::arg("camera"), py::arg("T_world_camera"),
           py::kw_only(), py::arg("sigma_mm") = py::none(), py::arg("inlier_probability") = py::none(),
           py::arg("name") = "",
           "Fuses one float32 depth map (mm) with its per-pixel inlier probability (float32, [0, 1], NaN = none) and "
           "sigma (float32 mm; None computes the geometric sigma).")
      .def("integrate_stereo", &PsdfVolume::integrate_stereo, py::arg("depth_mm"), py::arg("left"), py::arg("right"),
           py::arg("rig"), py::arg("T_world_camera"), py::kw_only(), py::arg("name") = "",
           "Fuses one active stereo frame: pi from the uint8 pattern pair and the inlier model, geometric sigma "
           "from the depth (what `binfuse fuse --method psdf` does with a ROBI view).")
      .def("integrate_observation", &PsdfVolume::integrate_observation, py::arg("observation"))
      .def("extract_mesh", &PsdfVolume::extract_mesh, py::kw_only(), py::arg("sigma_threshold_mm") = py::none(),
           py::arg("inlier_threshold") = py::none(), py::arg("normals") = true,
           "Marching cubes over converged voxels (sigma < sigma_threshold_mm, a / (a + b) > inlier_threshold; "
           "default: the volume's gate).")
      .def_static(
          "load",
          [](const fs::path& path, double depth_min_mm, double depth_max_mm, std::optional<double> kappa,
             std::optional<double> constant_tau_mm, std::optional<double> min_tau_mm, double sigma_threshold_mm,
             double inlier_threshold, const std::string& inlier_model) {
            VolumeHeader h;
            SparseGrid<PsdfVoxel> grid = load_volume<PsdfVoxel>(path, h);
            IntegrationConfig integration = integration_config(h.truncation_mm, depth_min_mm, depth_max_mm);
            TsdfConfig unused = kCli.tsdf;
            PsdfParams params = kCli.psdf;
            adopt_volume_parameters(h.parameters, path.string(), integration, unused, params);
            resumed_value("kappa", kappa, h.parameters, params.kappa, path);
            resumed_value("constant_tau_mm", constant_tau_mm, h.parameters, params.constant_tau_mm, path);
            resumed_value("min_tau_mm", min_tau_mm, h.parameters, params.min_tau_mm, path);
            return std::make_unique<PsdfVolume>(std::move(grid), integration, h.method, params, sigma_threshold_mm,
                                                inlier_threshold, inlier_model);
          },
          py::arg("path"), py::kw_only(), py::arg("depth_min_mm") = 0.0, py::arg("depth_max_mm") = inf,
          py::arg("kappa") = py::none(), py::arg("constant_tau_mm") = py::none(), py::arg("min_tau_mm") = py::none(),
          py::arg("sigma_threshold_mm") = kCli.sigma_threshold_mm, py::arg("inlier_threshold") = kCli.inlier_threshold,
          py::arg("inlier_model") = "",
          "Loads a saved PSDF volume to fuse more views into it, with the update settings it records (kappa, "
          "constant_tau_mm, min_tau_mm None: the volume's, else the defaults for a file that records none; a value "
          "that differs from a recorded one is refused). The gate and the inlier model are the caller's.")
      .def_property_readonly("variant", &PsdfVolume::variant)
      .def_property_readonly("kappa", &PsdfVolume::kappa)
      .def_property_readonly("min_tau_mm", &PsdfVolume::min_tau_mm)
      .def_property_readonly("sigma_threshold_mm", &PsdfVolume::sigma_threshold_mm)
      .def_property_readonly("inlier_threshold", &PsdfVolume::inlier_threshold);
  bind_volume_common<PsdfVolume>(psdf);
}

}  // namespace binfuse::python
