#include "binfuse/eval/closest_point.h"

#include <cmath>
#include <string>

#include "binfuse/core/error.h"

namespace binfuse::eval {

Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                          const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  // Barycentric region tests (vertex, edge and face regions of the triangle's Voronoi diagram).
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0f)) return a;  // degenerate (zero-area) triangle: its vertex a
  const float v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

namespace {

struct QueryState {
  const ClosestPointSurface* surface;
  const Mesh* mesh;
  Eigen::Vector3f p;
  ClosestPoint best;
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<QueryState*>(args->userPtr);
  const Triangle& t = s->mesh->triangles[args->primID];
  const Eigen::Vector3f q = closest_point_on_triangle(s->p, s->mesh->vertices[t[0]], s->mesh->vertices[t[1]],
                                                      s->mesh->vertices[t[2]]);
  const float d = (q - s->p).norm();
  if (d < s->best.distance) {
    s->best.found = true;
    s->best.distance = d;
    s->best.point = q;
    s->best.triangle = args->primID;
    args->query->radius = d;
    return true;
  }
  return false;
}

}  // namespace

ClosestPointSurface::ClosestPointSurface(Mesh mesh, std::vector<int32_t> triangle_labels)
    : mesh_(std::move(mesh)), labels_(std::move(triangle_labels)) {
  mesh_.validate("ground-truth surface");
  require(labels_.size() == mesh_.triangles.size(),
          "expected one label per triangle (" + std::to_string(mesh_.triangles.size()) + "), got " +
              std::to_string(labels_.size()),
          "ground-truth surface", "build the labels alongside the triangles");
  face_normals_.resize(mesh_.triangles.size());
  for (size_t i = 0; i < mesh_.triangles.size(); ++i) {
    const Triangle& t = mesh_.triangles[i];
    const Eigen::Vector3f n =
        (mesh_.vertices[t[1]] - mesh_.vertices[t[0]]).cross(mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
    const float len = n.norm();
    face_normals_[i] = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
  }
  device_ = rtcNewDevice(nullptr);
  require(device_ != nullptr, "Embree could not create a device", "ground-truth surface",
          "check that libembree3 is installed for this CPU");
  scene_ = rtcNewScene(device_);
  if (!mesh_.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh_.vertices.size()));
    for (size_t i = 0; i < mesh_.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = mesh_.vertices[i][k];
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(uint32_t), mesh_.triangles.size()));
    for (size_t i = 0; i < mesh_.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) idx[3 * i + static_cast<size_t>(k)] = mesh_.triangles[i][static_cast<size_t>(k)];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
}

ClosestPointSurface::~ClosestPointSurface() {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

ClosestPoint ClosestPointSurface::closest(const Eigen::Vector3f& p, float max_distance_mm) const {
  QueryState state{this, &mesh_, p, {}};
  if (mesh_.triangles.empty() || !p.allFinite()) return state.best;
  RTCPointQuery query;
  query.x = p.x();
  query.y = p.y();
  query.z = p.z();
  query.time = 0.0f;
  // Embree needs a finite radius to start; 1e7 mm covers any bin-picking scene.
  query.radius = std::isfinite(max_distance_mm) ? max_distance_mm : 1e7f;
  state.best.distance = query.radius;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene_, &query, &context, point_query_callback, &state);
  if (!state.best.found) {
    state.best.distance = std::numeric_limits<float>::infinity();
    return state.best;
  }
  state.best.label = labels_[state.best.triangle];
  return state.best;
}

float ClosestPointSurface::signed_distance(const Eigen::Vector3f& p, float max_distance_mm) const {
  const ClosestPoint c = closest(p, max_distance_mm);
  if (!c.found) return std::numeric_limits<float>::infinity();
  return face_normals_[c.triangle].dot(p - c.point) < 0.0f ? -c.distance : c.distance;
}

}  // namespace binfuse::eval
