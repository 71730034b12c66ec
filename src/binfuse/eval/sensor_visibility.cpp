#include "binfuse/eval/sensor_visibility.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <string>

#include "binfuse/core/error.h"

namespace binfuse::eval {

OcclusionScene::OcclusionScene(const Mesh& mesh) {
  mesh.validate("occlusion scene");
  device_ = rtcNewDevice(nullptr);
  require(device_ != nullptr, "Embree could not create a device", "occlusion scene (truth visibility)",
          "check that libembree3 is installed for this CPU");
  scene_ = rtcNewScene(device_);
  if (!mesh.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size()));
    for (size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = mesh.vertices[i][k];
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(uint32_t), mesh.triangles.size()));
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
      for (size_t k = 0; k < 3; ++k) idx[3 * i + k] = mesh.triangles[i][k];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
}

OcclusionScene::~OcclusionScene() {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

void OcclusionScene::segments_free(const Eigen::Vector3f* origins, const Eigen::Vector3f* ends, size_t count,
                                   uint8_t* is_free) const {
  // One stream call per batch lets Embree sort and packetise the rays itself.
  constexpr size_t kBatch = 256;
  RTCRay rays[kBatch];
  for (size_t start = 0; start < count; start += kBatch) {
    const size_t n = std::min(kBatch, count - start);
    for (size_t j = 0; j < n; ++j) {
      const Eigen::Vector3f& o = origins[start + j];
      const Eigen::Vector3f d = ends[start + j] - o;
      RTCRay& r = rays[j];
      r.org_x = o.x(), r.org_y = o.y(), r.org_z = o.z();
      r.dir_x = d.x(), r.dir_y = d.y(), r.dir_z = d.z();
      r.tnear = 0.0f;
      r.tfar = 1.0f;  // the segment ends at the eye centre, where no scene surface is
      r.time = 0.0f;
      r.mask = 0xFFFFFFFFu;
      r.id = static_cast<unsigned>(j);
      r.flags = 0;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    // Rays from neighbouring samples (they are drawn triangle by triangle) to one eye are coherent.
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcOccluded1M(scene_, &context, rays, static_cast<unsigned>(n), sizeof(RTCRay));
    // Embree marks an occluded ray by setting tfar to -inf.
    for (size_t j = 0; j < n; ++j) is_free[start + j] = rays[j].tfar >= 0.0f ? 1 : 0;
  }
}

size_t keep_seen_by_eye(const OcclusionScene& scene, const std::vector<Eigen::Vector3f>& points,
                        const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& reference_viewpoint,
                        const Eye& eye, const LineOfSightConfig& config, std::vector<uint8_t>& keep) {
  require(normals.size() == points.size() && keep.size() == points.size(),
          "points, normals and flags must have one entry per sample (" + std::to_string(points.size()) + ", " +
              std::to_string(normals.size()) + ", " + std::to_string(keep.size()) + ")",
          "keep_seen_by_eye", "draw the samples with their normals (sample_surface)");
  require(std::isfinite(config.surface_offset_mm) && config.surface_offset_mm >= 0.0,
          "surface_offset_mm must be a finite number >= 0", "LineOfSightConfig", "use 0.01");
  const Eigen::Matrix4d T_eye_world = eye.T_world_eye.inverse().matrix();
  const Eigen::Vector3f centre = eye.T_world_eye.translation().cast<float>();
  const Eigen::Vector3f reference = reference_viewpoint.cast<float>();
  const auto offset = static_cast<float>(config.surface_offset_mm);
  constexpr size_t kChunk = 2048;
  std::atomic<size_t> rays{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), kChunk), [&](const tbb::blocked_range<size_t>& r) {
    // Cheap tests first (front, image, facing); rays only for the points that pass them.
    std::vector<size_t> index;
    std::vector<Eigen::Vector3f> origins, ends;
    index.reserve(r.size());
    origins.reserve(r.size());
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (!keep[i]) continue;
      keep[i] = 0;
      const Eigen::Vector3f& p = points[i];
      const Eigen::Vector3d q = (T_eye_world * p.cast<double>().homogeneous()).head<3>();
      if (!(q.z() > 0.0)) continue;
      if (eye.camera != nullptr) {
        const Eigen::Vector2d uv = eye.camera->project(q);
        if (!eye.camera->contains(uv.x(), uv.y())) continue;
      }
      // The measured side of the surface is the one facing the reference (left) camera.
      const Eigen::Vector3f n = normals[i].dot(reference - p) >= 0.0f ? normals[i] : Eigen::Vector3f(-normals[i]);
      if (!(n.dot(centre - p) > 0.0f)) continue;
      index.push_back(i);
      origins.push_back(p + offset * n);
    }
    ends.assign(index.size(), centre);
    std::vector<uint8_t> open(index.size(), 0);
    scene.segments_free(origins.data(), ends.data(), index.size(), open.data());
    for (size_t j = 0; j < index.size(); ++j) keep[index[j]] = open[j];
    rays.fetch_add(index.size(), std::memory_order_relaxed);
  });
  return rays.load();
}

}  // namespace binfuse::eval
