#include "binfuse/sim/ray_scene.h"

#include <algorithm>
#include <limits>
#include <string>

#include "binfuse/core/error.h"

namespace binfuse::sim {

namespace {

// Intersect context that collects the geometry of every hit and rejects it, so one traversal
// visits all surfaces along the ray (Embree's documented context-filter mechanism).
struct CollectContext {
  RTCIntersectContext context;
  std::vector<unsigned>* geometries;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned geom = RTCHitN_geomID(args->hit, args->N, i);
    auto& seen = *ctx->geometries;
    if (std::find(seen.begin(), seen.end(), geom) == seen.end()) seen.push_back(geom);
    args->valid[i] = 0;  // reject: keep traversing
  }
}

// Returns the geometry's Embree id in `scene`.
unsigned add_mesh(RTCDevice device, RTCScene scene, const Mesh& mesh, const Pose& pose) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                       3 * sizeof(float), mesh.vertices.size()));
  const Eigen::Isometry3f t = pose.cast<float>();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f w = t * mesh.vertices[i];
    v[3 * i] = w.x(), v[3 * i + 1] = w.y(), v[3 * i + 2] = w.z();
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    for (size_t k = 0; k < 3; ++k) idx[3 * i + k] = mesh.triangles[i][k];
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  return id;
}

std::vector<Eigen::Vector3f> face_normals(const Mesh& mesh, const Pose& pose) {
  std::vector<Eigen::Vector3f> n(mesh.triangles.size());
  const Eigen::Matrix3f r = pose.linear().cast<float>();
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3f c = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    const float len = c.norm();
    n[i] = len > 0.0f ? Eigen::Vector3f(r * (c / len)) : Eigen::Vector3f(0, 0, 1);
  }
  return n;
}

}  // namespace

RayScene::RayScene(const SimScene& scene) {
  device_ = rtcNewDevice(nullptr);
  require(device_ != nullptr, "Embree device could not be created", "embree",
          "check that libembree3 works on this CPU (SSE4.2 or newer)");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);

  materials_.push_back(bin_material());
  materials_.push_back(material_preset("table"));
  std::vector<int> part_material_base;
  for (const PartModel& part : scene.parts) {
    part_material_base.push_back(static_cast<int>(materials_.size()));
    materials_.insert(materials_.end(), part.materials.begin(), part.materials.end());
  }
  const Mesh bin = make_bin_mesh(scene.bin);
  add_mesh(device_, scene_, bin, Pose::Identity());
  geometries_.push_back({0, face_normals(bin, Pose::Identity()), std::vector<int>(bin.triangles.size(), 0)});
  // The table is background like the bin (label 0), with its own matte material (index 1).
  const Mesh table = make_table_mesh(scene.bin);
  if (!table.empty()) {
    add_mesh(device_, scene_, table, Pose::Identity());
    geometries_.push_back({0, face_normals(table, Pose::Identity()), std::vector<int>(table.triangles.size(), 1)});
  }
  objects_scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(objects_scene_, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(objects_scene_, RTC_BUILD_QUALITY_HIGH);
  int label = 0;
  for (const SceneObject& object : scene.objects) {
    require(object.part >= 0 && static_cast<size_t>(object.part) < scene.parts.size(),
            "scene object refers to an unknown part", "scene", "index into SimScene::parts");
    const PartModel& part = scene.parts[static_cast<size_t>(object.part)];
    add_mesh(device_, scene_, part.mesh, object.T_world_object);
    const unsigned id = add_mesh(device_, objects_scene_, part.mesh, object.T_world_object);
    if (object_scene_labels_.size() <= id) object_scene_labels_.resize(id + 1, 0);
    object_scene_labels_[id] = label + 1;
    Geometry g{++label, face_normals(part.mesh, object.T_world_object), {}};
    g.materials.reserve(part.triangle_materials.size());
    for (uint16_t m : part.triangle_materials)
      g.materials.push_back(part_material_base[static_cast<size_t>(object.part)] + m);
    geometries_.push_back(std::move(g));
  }
  num_objects_ = label;
  rtcCommitScene(scene_);
  rtcCommitScene(objects_scene_);
}

RayScene::~RayScene() {
  if (objects_scene_) rtcReleaseScene(objects_scene_);
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

RayHit RayScene::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_near,
                           double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(o.x()), rh.ray.org_y = static_cast<float>(o.y()),
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x()), rh.ray.dir_y = static_cast<float>(d.y()),
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_near);
  rh.ray.tfar = static_cast<float>(std::min(t_far, 1e30));
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  const Geometry& g = geometries_[rh.hit.geomID];
  out.hit = true;
  out.t = rh.ray.tfar;
  out.label = g.label;
  out.material = g.materials[rh.hit.primID];
  out.normal = g.face_normals[rh.hit.primID].cast<double>();
  if (out.normal.dot(d) > 0.0) out.normal = -out.normal;  // seen from behind (open meshes)
  return out;
}

bool RayScene::occluded(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_near,
                        double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  ray.org_x = static_cast<float>(o.x()), ray.org_y = static_cast<float>(o.y()),
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x()), ray.dir_y = static_cast<float>(d.y()),
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(t_near);
  ray.tfar = static_cast<float>(t_far);
  ray.mask = 0xFFFFFFFFu;
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

void RayScene::object_labels(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             std::vector<int>& labels, std::vector<unsigned>& scratch) const {
  scratch.clear();
  CollectContext ctx;
  rtcInitIntersectContext(&ctx.context);
  ctx.context.filter = collect_filter;
  ctx.geometries = &scratch;
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(o.x()), rh.ray.org_y = static_cast<float>(o.y()),
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x()), rh.ray.dir_y = static_cast<float>(d.y()),
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(objects_scene_, &ctx.context, &rh);
  for (unsigned g : scratch) labels.push_back(object_scene_labels_[g]);
}

}  // namespace binfuse::sim
