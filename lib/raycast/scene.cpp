#include "raycast/scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace umbra::raycast {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

// Embree reports through a callback; keep the last message and throw after the call that failed.
struct ErrorState {
  std::string message;
};

void on_error(void* user, RTCError code, const char* text) {
  auto* state = static_cast<ErrorState*>(user);
  state->message = std::string("Embree: ") + error_name(code) + (text ? std::string(": ") + text : "");
}

// The per-axis median of (an even spread of at most 100k of) the vertices: the float coordinates are most
// precise around it, so it belongs where the bulk of the model is. The centre of the bounds would follow one stray
// far triangle (at 1e8 m, 12,229 item ids of a 40 m square changed).
Eigen::Vector3d bulk_centre(const mesh::TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size(), stride = std::max<std::size_t>(1, n / 100000);
  Eigen::Vector3d centre;
  std::vector<double> values;
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t i = 0; i < n; i += stride) values.push_back(mesh.vertices[i][axis]);
    if (values.empty()) return Eigen::Vector3d::Zero();
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(values.size() / 2), values.end());
    centre[axis] = values[values.size() / 2];
  }
  return centre;
}

}  // namespace

struct Scene::Impl {
  ErrorState errors;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;

  void check(const char* what) {
    const RTCError code = rtcGetDeviceError(device);
    if (code != RTC_ERROR_NONE || !errors.message.empty()) {
      const std::string message = errors.message.empty() ? std::string("Embree: ") + error_name(code) : errors.message;
      throw Error(std::string(what) + ": " + message);
    }
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Scene::Scene(const mesh::TriangleMesh& mesh) : impl_(std::make_unique<Impl>()), mesh_(mesh) {
  mesh.validate("scene");
  if (mesh.faces.empty()) throw Error("scene: the mesh has no faces");
  const auto [lo, hi] = mesh.bounds();
  origin_.origin = bulk_centre(mesh);
  const std::vector<Eigen::Vector3d> normals = mesh.face_normals();
  planes_.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    planes_[f] = FacePlane{normals[f], normals[f].dot(mesh.vertices[mesh.faces[f][0]] - origin_.origin)};
  extent_ = (hi - lo).norm();

  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error(std::string("Embree: cannot create a device: ") + error_name(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(impl_->device, on_error, &impl_->errors);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads vertex buffers 16 bytes at a time: one float of padding at the end.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size() + 1));
  auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                      3 * sizeof(std::uint32_t), mesh.faces.size()));
  impl_->check("scene: allocating geometry buffers");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f p = origin_.to_local(mesh.vertices[i]);
    vertices[3 * i] = p.x();
    vertices[3 * i + 1] = p.y();
    vertices[3 * i + 2] = p.z();
  }
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = mesh.faces[f][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
  impl_->check("scene: building the BVH");
}

Scene::~Scene() = default;

namespace {

void fill_ray(RTCRayHit& rh, const Eigen::Vector3f& o, const Eigen::Vector3d& d, double t_near, double t_far) {
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = float(d.x());
  rh.ray.dir_y = float(d.y());
  rh.ray.dir_z = float(d.z());
  rh.ray.tnear = float(t_near);
  rh.ray.tfar = std::isinf(t_far) ? std::numeric_limits<float>::infinity() : float(t_far);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
}

// Embree asserts (and aborts the process) on a ray with an origin beyond ~1.8e18 or a non-finite direction;
// such a ray cannot meet a scene held in floats anyway, so it misses. The readers refuse such cameras with
// a message (io::kMaxCameraDistance); this keeps any other path from aborting.
bool traceable(const Eigen::Vector3f& local_origin, const Eigen::Vector3d& direction) {
  constexpr float kLargest = 1e18f;
  // Written out (not Eigen's allFinite and cwiseAbs): it runs for every ray. A NaN fails every comparison.
  return std::abs(local_origin.x()) < kLargest && std::abs(local_origin.y()) < kLargest &&
         std::abs(local_origin.z()) < kLargest && std::isfinite(direction.x()) && std::isfinite(direction.y()) &&
         std::isfinite(direction.z()) && direction.squaredNorm() > 0;
}

// A direction component for Embree's coherent packets: one smaller than 1e-18 in magnitude becomes +0. Embree
// takes the reciprocal of such a component as +1e18 whatever its sign, while the packet's frustum sorts the ray by
// its sign: a nadir pushbroom's rays carry along-track components of +-1e-19 (rounding in its rotations), and the
// packets that held both signs lost all their hits (16 black columns beside nadir). +0 is positive to both.
float packet_component(float d) { return std::abs(d) < 1e-18f ? 0.0f : d; }

// A packet's rays in the local float frame; `lanes` marks the traced ones (-1) as Embree wants. Embree's
// coherent path reads every lane, traced or not: an untraced lane holds a harmless ray.
void fill_packet(const LocalOrigin& origin, const std::array<Eigen::Vector3d, 16>& origins,
                 const std::array<Eigen::Vector3d, 16>& directions, const std::array<bool, 16>& valid, double t_near,
                 RTCRay16& packet, int (&lanes)[16]) {
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector3f local = origin.to_local(origins[i]);
    const bool traced = valid[i] && traceable(local, directions[i]);
    lanes[i] = traced ? -1 : 0;
    const Eigen::Vector3f o = traced ? local : Eigen::Vector3f(Eigen::Vector3f::Zero());
    const Eigen::Vector3f d = traced ? Eigen::Vector3f(directions[i].cast<float>()) : Eigen::Vector3f(Eigen::Vector3f::UnitZ());
    packet.org_x[i] = o.x();
    packet.org_y[i] = o.y();
    packet.org_z[i] = o.z();
    packet.dir_x[i] = packet_component(d.x());
    packet.dir_y[i] = packet_component(d.y());
    packet.dir_z[i] = packet_component(d.z());
    packet.tnear[i] = float(t_near);
    packet.tfar[i] = std::numeric_limits<float>::infinity();
    packet.mask[i] = 0xFFFFFFFFu;
    packet.flags[i] = 0;
    packet.time[i] = 0;
  }
}

}  // namespace

double Scene::exact_distance(std::uint32_t face, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                             double near_distance) const {
  const FacePlane& plane = planes_[face];
  const double along = plane.normal.dot(direction);
  if (!(std::abs(along) > 1e-9)) return near_distance;
  const double t = (plane.offset - plane.normal.dot(origin - origin_.origin)) / along;
  // Embree's answer is within float precision of the local coordinates and the range: a plane answer far from
  // it is a nearly degenerate face's, not a better one.
  const double tolerance = 1e-5 * (std::abs(near_distance) + extent_);
  return std::abs(t - near_distance) <= tolerance ? t : near_distance;
}

std::optional<Hit> Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                                    double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  const Eigen::Vector3f local = origin_.to_local(origin);
  if (!traceable(local, direction)) return std::nullopt;
  fill_ray(rh, local, direction, t_near, t_far);
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const std::uint32_t face = rh.hit.primID;
  return Hit{face, exact_distance(face, origin, direction, double(rh.ray.tfar)), planes_[face].normal};
}

bool Scene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                     double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  const Eigen::Vector3f local = origin_.to_local(origin);
  if (!traceable(local, direction)) return false;
  fill_ray(rh, local, direction, t_near, t_far);
  rtcOccluded1(impl_->scene, &context, &rh.ray);
  return rh.ray.tfar < 0;  // Embree marks a blocked ray with tfar = -inf
}

void Scene::occluded16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                       const std::array<bool, 16>& valid, double t_near, std::array<bool, 16>& blocked) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRay16 packet;
  alignas(64) int lanes[16];
  fill_packet(origin_, origins, directions, valid, t_near, packet, lanes);
  rtcOccluded16(lanes, impl_->scene, &context, &packet);
  for (int i = 0; i < 16; ++i) blocked[i] = lanes[i] != 0 && packet.tfar[i] < 0;
}

void Scene::trace16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                    const std::array<bool, 16>& valid, std::array<std::uint32_t, 16>& faces,
                    std::array<double, 16>& distances) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int lanes[16];
  fill_packet(origin_, origins, directions, valid, 0.0, packet.ray, lanes);
  for (int i = 0; i < 16; ++i) packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect16(lanes, impl_->scene, &context, &packet);
  for (int i = 0; i < 16; ++i) {
    const bool hit = lanes[i] != 0 && packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    faces[i] = hit ? packet.hit.primID[i] : kNoFace;
    distances[i] = hit ? exact_distance(faces[i], origins[i], directions[i], double(packet.ray.tfar[i]))
                       : double(packet.ray.tfar[i]);
  }
}

void Scene::intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                        const std::array<bool, 16>& valid, std::array<std::uint32_t, 16>& faces,
                        std::array<float, 16>& distances) const {
  std::array<double, 16> exact;
  trace16(origins, directions, valid, faces, exact);
  for (int i = 0; i < 16; ++i) distances[i] = float(exact[i]);
}

void Scene::intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                        const std::array<bool, 16>& valid, std::array<std::optional<Hit>, 16>& hits) const {
  std::array<std::uint32_t, 16> faces;
  std::array<double, 16> distances;
  trace16(origins, directions, valid, faces, distances);
  for (int i = 0; i < 16; ++i) {
    if (faces[i] == kNoFace) {
      hits[i].reset();
      continue;
    }
    hits[i] = Hit{faces[i], distances[i], planes_[faces[i]].normal};
  }
}

}  // namespace umbra::raycast
