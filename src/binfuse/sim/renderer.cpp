#include "binfuse/sim/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/sim/image_pool.h"

namespace binfuse::sim {

namespace {

constexpr double kPi = std::numbers::pi;

struct Radiance {
  double projector = 0.0;  // projector-lit (units: grey value / exposure_dn)
  double ambient = 0.0;    // room light only
};

double schlick(double f0, double cos_theta) {
  const double m = std::clamp(1.0 - cos_theta, 0.0, 1.0);
  return f0 + (1.0 - f0) * m * m * m * m * m;
}

// GGX / Trowbridge-Reitz microfacet BRDF with Smith-Schlick visibility and Schlick Fresnel.
double ggx_brdf(const Material& m, double ndl, double ndv, double ndh, double vdh) {
  const double a2 = m.roughness * m.roughness;
  const double denom = ndh * ndh * (a2 - 1.0) + 1.0;
  const double d = a2 / (kPi * denom * denom);
  const double k = m.roughness / 2.0;
  const double g = (ndl / (ndl * (1.0 - k) + k)) * (ndv / (ndv * (1.0 - k) + k));
  return d * g * schlick(m.specular_weight, vdh) / (4.0 * ndl * ndv);
}

class Shader {
 public:
  Shader(const RayScene& scene, const RenderConfig& config, const Pose& T_world_projector, double fx)
      : scene_(scene),
        config_(config),
        pattern_(config.projector, fx),
        T_projector_world_(T_world_projector.inverse()),
        projector_(T_world_projector.translation()),
        fx_(fx) {}

  // Radiance leaving point p (normal n, facing the viewer) towards unit direction `to_viewer`,
  // lit by the projector and the room. `path_mm`: distance travelled from the camera, for the
  // pixel footprint. `sprayed` evaluates the matte coating instead of the material.
  Radiance direct(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Material& m,
                  const Eigen::Vector3d& to_viewer, double path_mm, bool lit, double pattern) const {
    Radiance r;
    // Room light from above (a sky-like hemisphere): faces turned up are lit more than walls.
    r.ambient = config_.projector.ambient * m.albedo * (0.6 + 0.4 * std::clamp(n.z(), -1.0, 1.0));
    if (!lit) return r;
    const Eigen::Vector3d to_light = projector_ - p;
    const double dist = to_light.norm();
    const Eigen::Vector3d l = to_light / dist;
    const double ndl = n.dot(l), ndv = n.dot(to_viewer);
    if (ndl <= 0.0 || ndv <= 0.0) return r;
    const double ref = config_.projector.reference_distance_mm;
    const double irradiance = pattern * ref * ref / (dist * dist) * ndl;
    double brdf_pi = m.albedo;  // pi x BRDF: a white Lambertian dot centre at 450 mm gives 1
    if (m.specular_weight > 0.0) {
      const Eigen::Vector3d h = (l + to_viewer).normalized();
      brdf_pi += kPi * ggx_brdf(m, ndl, ndv, std::max(0.0, n.dot(h)), std::max(0.0, to_viewer.dot(h)));
    }
    (void)path_mm;
    r.projector = irradiance * brdf_pi;
    return r;
  }

  // Whether p sees the projector, and the pattern value there.
  bool lit(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double path_mm, double& pattern,
           uint64_t& rays) const {
    const Eigen::Vector3d to_light = projector_ - p;
    if (n.dot(to_light) <= 0.0) return false;
    ++rays;
    if (scene_.occluded(p + config_.surface_offset_mm * n, to_light, 0.0, 1.0 - 1e-4)) return false;
    const Eigen::Vector3d q = T_projector_world_ * p;
    // Camera pixel footprint seen from the projector: the pixel's angular size scaled by the
    // distance ratio, as a standard deviation (a box of width 1 has sigma 0.29; optics add some).
    const double footprint = 0.35 / fx_ * path_mm / std::max(q.norm(), 1e-6);
    pattern = pattern_.value(q, footprint);
    return true;
  }

  struct Pixel {
    Radiance real, sprayed;
  };

  // Shades the camera ray origin + t dir (dir not necessarily unit) that hit `hit`: the real
  // materials and, when `sprayed`, the matte coating at the same hit (one ray serves both pairs and
  // the projector-off image, whose radiance is the real ambient part).
  Pixel shade(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const RayHit& hit,
              bool sprayed, uint64_t& rays) const {
    Pixel px;
    const Eigen::Vector3d unit_dir = dir.normalized();
    const double path = hit.t * dir.norm();
    const Eigen::Vector3d p = origin + hit.t * dir;
    const Eigen::Vector3d& n = hit.normal;
    const Material& m = scene_.materials()[static_cast<size_t>(hit.material)];
    double pattern = 0.0;
    const bool is_lit = lit(p, n, path, pattern, rays);
    px.real = direct(p, n, m, -unit_dir, path, is_lit, pattern);
    if (sprayed)
      px.sprayed = hit.label > 0 ? direct(p, n, sprayed_, -unit_dir, path, is_lit, pattern) : px.real;
    if (config_.mirror_bounce && m.has_mirror_bounce()) {
      const Eigen::Vector3d r = unit_dir - 2.0 * unit_dir.dot(n) * n;
      const double weight = m.mirror_weight * schlick(m.specular_weight, std::max(0.0, -unit_dir.dot(n)));
      const Eigen::Vector3d start = p + config_.surface_offset_mm * n;
      const RayHit second = scene_.intersect(start, r, 0.0, 1e30);
      ++rays;
      if (second.hit) {
        const Eigen::Vector3d q = start + second.t * r;
        const Material& mq = scene_.materials()[static_cast<size_t>(second.material)];
        double pattern_q = 0.0;
        const bool lit_q = lit(q, second.normal, path + second.t, pattern_q, rays);
        const Radiance rq = direct(q, second.normal, mq, -r, path + second.t, lit_q, pattern_q);
        px.real.projector += weight * rq.projector;
        px.real.ambient += weight * rq.ambient;
      }
    }
    return px;
  }

 private:
  const RayScene& scene_;
  const RenderConfig& config_;
  DotPattern pattern_;
  Pose T_projector_world_;
  Eigen::Vector3d projector_;
  double fx_;
  Material sprayed_ = sprayed_material();
};

Eigen::Vector3d pixel_ray(const Camera& c, const Pose& T_world_camera, int u, int v) {
  return T_world_camera.linear() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
}

struct CameraRadiance {
  FloatImage real_on, real_off, sprayed_on;
  uint64_t rays = 0;
};

// One camera: each pixel's ray is traced once; its hit is shaded for every requested image
// (projector on, off, sprayed), so the pairs share geometry, shadow and mirror rays.
CameraRadiance render_camera(const RayScene& scene, const Shader& shader, const Camera& cam,
                             const Pose& T_world_camera, const RenderConfig& config, DepthImage* depth,
                             LabelImage* labels, cv::Mat_<uint8_t>* materials) {
  CameraRadiance out;
  // Every image of a view comes from the pool (image_pool.h): no page faults in the next view.
  out.real_on = pooled_image(cam.height, cam.width, 0.0f);
  if (config.projector_off_images) out.real_off = pooled_image(cam.height, cam.width, 0.0f);
  if (config.sprayed_images) out.sprayed_on = pooled_image(cam.height, cam.width, 0.0f);
  const bool off = config.projector_off_images, sprayed = config.sprayed_images;
  if (depth) *depth = pooled_image(cam.height, cam.width, 0.0f);
  if (labels) *labels = pooled_image(cam.height, cam.width, int32_t{-1});
  if (materials) *materials = pooled_image(cam.height, cam.width, uint8_t{0});
  const Eigen::Vector3d origin = T_world_camera.translation();
  tbb::combinable<uint64_t> rays_cast([] { return uint64_t{0}; });
  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height, 4), [&](const tbb::blocked_range<int>& rows) {
    uint64_t& rays = rays_cast.local();
    for (int v = rows.begin(); v < rows.end(); ++v)
      for (int u = 0; u < cam.width; ++u) {
        const Eigen::Vector3d dir = pixel_ray(cam, T_world_camera, u, v);  // camera-frame z = 1
        const RayHit hit = scene.intersect(origin, dir);
        ++rays;
        if (!hit.hit) continue;
        if (depth) (*depth)(v, u) = static_cast<float>(hit.t);
        if (labels) (*labels)(v, u) = hit.label;
        if (materials) (*materials)(v, u) = static_cast<uint8_t>(std::min(hit.material + 1, 255));
        const Shader::Pixel px = shader.shade(origin, dir, hit, sprayed, rays);
        out.real_on(v, u) = static_cast<float>(px.real.projector + px.real.ambient);
        if (off) out.real_off(v, u) = static_cast<float>(px.real.ambient);
        if (sprayed) out.sprayed_on(v, u) = static_cast<float>(px.sprayed.projector + px.sprayed.ambient);
      }
  });
  out.rays = rays_cast.combine(std::plus<uint64_t>());
  return out;
}

}  // namespace

void RenderConfig::validate() const {
  projector.validate();
  sensor.validate();
  require(surface_offset_mm > 0.0 && surface_offset_mm < 1.0, "surface offset must be in (0, 1) mm",
          "surface_offset_mm", "use about 0.01 mm");
}

Pose projector_pose(const StereoRig& rig, const Pose& T_world_left) {
  Pose offset = Pose::Identity();
  offset.translation() = Eigen::Vector3d(rig.baseline_mm / 2.0, 0.0, 0.0);
  return T_world_left * offset;
}

Pose right_camera_pose(const StereoRig& rig, const Pose& T_world_left) {
  Pose offset = Pose::Identity();
  offset.translation() = Eigen::Vector3d(rig.baseline_mm, 0.0, 0.0);
  return T_world_left * offset;
}

TracedView trace_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                      const RenderConfig& config) {
  config.validate();
  rig.validate("render_view");
  const Shader shader(scene, config, projector_pose(rig, T_world_left), rig.left.fx);
  TracedView t;
  t.config = config;
  ViewImages& v = t.images;
  // The cameras are independent: run as tasks (each also parallel inside), so no thread idles at
  // the end of one camera's rows.
  CameraRadiance left, right;
  tbb::parallel_invoke(
      [&] { left = render_camera(scene, shader, rig.left, T_world_left, config, &v.exact_depth, &v.labels, &v.material_ids); },
      [&] {
        right = render_camera(scene, shader, rig.right, right_camera_pose(rig, T_world_left), config,
                              &v.exact_depth_right, nullptr, nullptr);
      });
  v.rays_cast = left.rays + right.rays;
  t.left_on = left.real_on, t.right_on = right.real_on;
  t.left_off = left.real_off, t.right_off = right.real_off;
  t.left_sprayed = left.sprayed_on, t.right_sprayed = right.sprayed_on;
  return t;
}

void expose_image(TracedView& t, Exposure which, uint64_t seed) {
  const SensorConfig& s = t.config.sensor;
  ViewImages& v = t.images;
  // Stream numbers: one noise stream per image of the view (sensor.h).
  const auto run = [&](const FloatImage& radiance, double gain, uint64_t stream, GrayImage& out) {
    if (!radiance.empty()) out = expose(radiance, s, gain, seed, stream);
  };
  switch (which) {
    case Exposure::pattern_left: return run(t.left_on, 1.0, 0, v.pattern_left);
    case Exposure::pattern_right: return run(t.right_on, 1.0, 1, v.pattern_right);
    case Exposure::stereo_left: return run(t.left_off, s.ambient_exposure_gain, 2, v.stereo_left);
    case Exposure::stereo_right: return run(t.right_off, s.ambient_exposure_gain, 3, v.stereo_right);
    case Exposure::sprayed_left: return run(t.left_sprayed, 1.0, 4, v.sprayed_left);
    case Exposure::sprayed_right: return run(t.right_sprayed, 1.0, 5, v.sprayed_right);
  }
}

ViewImages render_view(const RayScene& scene, const StereoRig& rig, const Pose& T_world_left,
                       const RenderConfig& config, uint64_t seed) {
  TracedView t = trace_view(scene, rig, T_world_left, config);
  // The six exposures are independent: run as tasks (each also parallel inside).
  tbb::task_group exposures;
  for (Exposure e : {Exposure::pattern_left, Exposure::pattern_right, Exposure::stereo_left,
                     Exposure::stereo_right, Exposure::sprayed_left, Exposure::sprayed_right})
    exposures.run([&t, e, seed] { expose_image(t, e, seed); });
  exposures.wait();
  return std::move(t.images);
}

cv::Mat_<uint8_t> right_visible_mask(const StereoRig& rig, const DepthImage& left,
                                     const DepthImage& right, double tolerance_mm) {
  cv::Mat_<uint8_t> mask = pooled_image(left.rows, left.cols, uint8_t{0});
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const float z = left(y, x);
      if (!is_valid_depth(z)) continue;
      const auto xr = static_cast<int>(std::lround(rig.right_column(x, z)));
      if (xr < 0 || xr >= right.cols || y >= right.rows) continue;
      // Rectified pair: the point's depth is the same in both cameras.
      if (std::abs(right(y, xr) - z) < tolerance_mm) mask(y, x) = 255;
    }
  return mask;
}

void render_truth(const RayScene& scene, const Camera& cam, const Pose& T_world_camera,
                  DepthImage& depth, LabelImage& labels) {
  depth = DepthImage(cam.height, cam.width, 0.0f);
  labels = LabelImage(cam.height, cam.width, -1);
  const Eigen::Vector3d origin = T_world_camera.translation();
  tbb::parallel_for(0, cam.height, [&](int v) {
    for (int u = 0; u < cam.width; ++u) {
      const RayHit hit = scene.intersect(origin, pixel_ray(cam, T_world_camera, u, v));
      if (!hit.hit) continue;
      depth(v, u) = static_cast<float>(hit.t);
      labels(v, u) = hit.label;
    }
  });
}

double Visibility::fraction(int object) const {
  const auto k = static_cast<size_t>(object);
  if (k >= projected_px.size() || projected_px[k] == 0) return 0.0;
  return static_cast<double>(visible_px[k]) / static_cast<double>(projected_px[k]);
}

Visibility compute_visibility(const RayScene& scene, const Camera& cam, const Pose& T_world_camera,
                              const LabelImage& labels) {
  const auto n = static_cast<size_t>(scene.num_objects() + 1);
  tbb::combinable<std::vector<int64_t>> projected([n] { return std::vector<int64_t>(n, 0); });
  const Eigen::Vector3d origin = T_world_camera.translation();
  tbb::parallel_for(0, cam.height, [&](int v) {
    auto& counts = projected.local();
    std::vector<int> hit_labels;
    std::vector<unsigned> scratch;
    for (int u = 0; u < cam.width; ++u) {
      hit_labels.clear();
      scene.object_labels(origin, pixel_ray(cam, T_world_camera, u, v), hit_labels, scratch);
      for (int l : hit_labels) ++counts[static_cast<size_t>(l)];
    }
  });
  Visibility vis;
  vis.projected_px.assign(n, 0);
  vis.visible_px.assign(n, 0);
  projected.combine_each([&](const std::vector<int64_t>& c) {
    for (size_t k = 0; k < n; ++k) vis.projected_px[k] += c[k];
  });
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u)
      if (labels(v, u) > 0 && static_cast<size_t>(labels(v, u)) < n) ++vis.visible_px[static_cast<size_t>(labels(v, u))];
  return vis;
}

}  // namespace binfuse::sim
