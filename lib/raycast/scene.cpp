#include "raycast/scene.hpp"

#include <embree3/rtcore.h>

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
  normals_ = mesh.face_normals();
  if (mesh.faces.empty()) throw Error("scene: the mesh has no faces");
  const auto [lo, hi] = mesh.bounds();
  origin_.origin = 0.5 * (lo + hi);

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
    packet.dir_x[i] = d.x();
    packet.dir_y[i] = d.y();
    packet.dir_z[i] = d.z();
    packet.tnear[i] = float(t_near);
    packet.tfar[i] = std::numeric_limits<float>::infinity();
    packet.mask[i] = 0xFFFFFFFFu;
    packet.flags[i] = 0;
    packet.time[i] = 0;
  }
}

}  // namespace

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
  return Hit{rh.hit.primID, double(rh.ray.tfar), normals_[rh.hit.primID]};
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

void Scene::intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                        const std::array<bool, 16>& valid, std::array<std::uint32_t, 16>& faces,
                        std::array<float, 16>& distances) const {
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
    distances[i] = packet.ray.tfar[i];
  }
}

void Scene::intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                        const std::array<bool, 16>& valid, std::array<std::optional<Hit>, 16>& hits) const {
  std::array<std::uint32_t, 16> faces;
  std::array<float, 16> distances;
  intersect16(origins, directions, valid, faces, distances);
  for (int i = 0; i < 16; ++i) {
    if (faces[i] == kNoFace) {
      hits[i].reset();
      continue;
    }
    hits[i] = Hit{faces[i], double(distances[i]), normals_[faces[i]]};
  }
}

}  // namespace umbra::raycast
