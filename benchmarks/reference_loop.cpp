#include "reference_loop.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace umbra::bench::reference {

struct Loop::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Loop::Loop(const std::vector<Eigen::Vector3f>& vertices, const std::vector<std::array<std::uint32_t, 3>>& faces)
    : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), vertices.size() + 1));
  auto* f = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                3 * sizeof(std::uint32_t), faces.size()));
  if (!v || !f) throw std::runtime_error("reference loop: Embree could not allocate the geometry");
  for (std::size_t i = 0; i < vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = vertices[i][k];
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) f[3 * i + k] = faces[i][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
}

Loop::~Loop() = default;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// One 4x4 tile of pixel-centre rays from a pinhole camera; lanes outside the image are invalid.
void tile_rays(const Pinhole& c, int tx, int ty, RTCRayHit16& packet, int (&valid)[16]) {
  const Eigen::Matrix3f world_from_cam = c.cam_from_world.transpose();
  for (int l = 0; l < 16; ++l) {
    const int x = 4 * tx + (l & 3), y = 4 * ty + (l >> 2);
    valid[l] = x < c.width && y < c.height ? -1 : 0;
    const Eigen::Vector3f d =
        (world_from_cam * Eigen::Vector3f((x + 0.5f - c.cx) / c.fx, (y + 0.5f - c.cy) / c.fy, 1.f)).normalized();
    packet.ray.org_x[l] = c.centre.x();
    packet.ray.org_y[l] = c.centre.y();
    packet.ray.org_z[l] = c.centre.z();
    packet.ray.dir_x[l] = d.x();
    packet.ray.dir_y[l] = d.y();
    packet.ray.dir_z[l] = d.z();
    packet.ray.tnear[l] = 0;
    packet.ray.tfar[l] = kInf;
    packet.ray.mask[l] = 0xFFFFFFFFu;
    packet.ray.flags[l] = 0;
    packet.ray.time[l] = 0;
    packet.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
  }
}

template <class PerTile>
void for_each_tile(const Pinhole& c, PerTile&& per_tile) {
  const int tiles_x = (c.width + 3) / 4, tiles_y = (c.height + 3) / 4;
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y), [&](const tbb::blocked_range<int>& rows) {
    for (int ty = rows.begin(); ty != rows.end(); ++ty)
      for (int tx = 0; tx < tiles_x; ++tx) per_tile(tx, ty);
  });
}

struct TileHits {
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
};

void cast_tile(RTCScene scene, const Pinhole& c, int tx, int ty, TileHits& t) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  tile_rays(c, tx, ty, t.packet, t.valid);
  rtcIntersect16(t.valid, scene, &context, &t.packet);
}

bool hit(const TileHits& t, int l) { return t.valid[l] && t.packet.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID; }

Eigen::Vector3f hit_point(const RTCRayHit16& p, int l) {
  return {p.ray.org_x[l] + p.ray.tfar[l] * p.ray.dir_x[l], p.ray.org_y[l] + p.ray.tfar[l] * p.ray.dir_y[l],
          p.ray.org_z[l] + p.ray.tfar[l] * p.ray.dir_z[l]};
}

// The unit normal on the side the ray came from.
Eigen::Vector3f facing_normal(const RTCRayHit16& p, int l) {
  Eigen::Vector3f n(p.hit.Ng_x[l], p.hit.Ng_y[l], p.hit.Ng_z[l]);
  n.normalize();
  const Eigen::Vector3f d(p.ray.dir_x[l], p.ray.dir_y[l], p.ray.dir_z[l]);
  return n.dot(d) > 0 ? Eigen::Vector3f(-n) : n;
}

// Occlusion rays toward the sun for the lanes with cos > 0; `lit` gets 1 where nothing is in the way.
int cast_shadows(RTCScene scene, const TileHits& t, const Shading& s, std::array<float, 16>& cosine,
                 std::array<std::uint8_t, 16>& lit) {
  alignas(64) RTCRay16 shadow;
  alignas(64) int valid[16];
  int rays = 0;
  for (int l = 0; l < 16; ++l) {
    lit[l] = 0;
    cosine[l] = 0;
    valid[l] = 0;
    Eigen::Vector3f o = Eigen::Vector3f::Zero();
    if (hit(t, l)) {
      const Eigen::Vector3f n = facing_normal(t.packet, l);
      cosine[l] = n.dot(s.toward_sun);
      if (cosine[l] > 0) {
        valid[l] = -1;
        ++rays;
        o = hit_point(t.packet, l) + s.offset * n;
      }
    }
    shadow.org_x[l] = o.x();
    shadow.org_y[l] = o.y();
    shadow.org_z[l] = o.z();
    shadow.dir_x[l] = s.toward_sun.x();
    shadow.dir_y[l] = s.toward_sun.y();
    shadow.dir_z[l] = s.toward_sun.z();
    shadow.tnear[l] = s.offset;
    shadow.tfar[l] = kInf;
    shadow.mask[l] = 0xFFFFFFFFu;
    shadow.flags[l] = 0;
    shadow.time[l] = 0;
  }
  if (rays == 0) return 0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcOccluded16(valid, scene, &context, &shadow);
  // Embree sets tfar to -inf on an occluded lane.
  for (int l = 0; l < 16; ++l) lit[l] = valid[l] && shadow.tfar[l] >= 0;
  return rays;
}

float bilinear(const Photo& p, float u, float v) {
  const int w = p.camera.width, h = p.camera.height;
  const float fx = std::clamp(u - 0.5f, 0.f, float(w - 1)), fy = std::clamp(v - 0.5f, 0.f, float(h - 1));
  const int x0 = int(fx), y0 = int(fy), x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float tx = fx - x0, ty = fy - y0;
  const float* row0 = p.pixels + std::size_t(y0) * w;
  const float* row1 = p.pixels + std::size_t(y1) * w;
  return (1 - ty) * ((1 - tx) * row0[x0] + tx * row0[x1]) + ty * ((1 - tx) * row1[x0] + tx * row1[x1]);
}

// The value of point x on primitive `prim` seen from `toward_view`: from the photo that sees it there and looks
// at it from the direction closest to the new view's; NaN when no photo does.
float texture(const std::vector<Photo>& photos, const Eigen::Vector3f& x, std::uint32_t prim,
              const Eigen::Vector3f& toward_view) {
  float best = -2, value = NAN;
  for (const auto& p : photos) {
    const Pinhole& c = p.camera;
    const Eigen::Vector3f q = c.cam_from_world * (x - c.centre);
    if (q.z() <= 0) continue;
    const float u = c.fx * q.x() / q.z() + c.cx, v = c.fy * q.y() / q.z() + c.cy;
    if (!(u >= 0 && v >= 0 && u < c.width && v < c.height)) continue;
    // umbra's default visibility test: the same primitive, or a depth within 0.5% (faces smaller than a pixel).
    const std::size_t i = std::size_t(int(v)) * c.width + int(u);
    const Eigen::Vector3f back = c.centre - x;
    const float range = back.norm();
    if (p.ids[i] != prim + 1 && !(p.ids[i] != 0 && std::abs(p.range[i] - range) <= 0.005f * range)) continue;
    const float score = toward_view.dot(back / range);
    if (score > best) {
      best = score;
      value = bilinear(p, u, v);
    }
  }
  return value;
}

}  // namespace

void Loop::item_buffer(const Pinhole& camera, std::vector<std::uint32_t>& ids, std::vector<float>& range) const {
  ids.assign(std::size_t(camera.width) * camera.height, 0);
  range.assign(ids.size(), NAN);
  for_each_tile(camera, [&](int tx, int ty) {
    TileHits t;
    cast_tile(impl_->scene, camera, tx, ty, t);
    for (int l = 0; l < 16; ++l) {
      if (!hit(t, l)) continue;
      const std::size_t i = std::size_t(4 * ty + (l >> 2)) * camera.width + 4 * tx + (l & 3);
      ids[i] = t.packet.hit.primID[l] + 1;
      range[i] = t.packet.ray.tfar[l];
    }
  });
}

std::size_t Loop::shadow_buffer(const Pinhole& camera, const Shading& shading, std::vector<std::uint8_t>& lit) const {
  lit.assign(std::size_t(camera.width) * camera.height, 0);
  std::atomic<std::size_t> rays{0};
  for_each_tile(camera, [&](int tx, int ty) {
    TileHits t;
    cast_tile(impl_->scene, camera, tx, ty, t);
    std::array<float, 16> cosine;
    std::array<std::uint8_t, 16> tile_lit;
    rays += std::size_t(cast_shadows(impl_->scene, t, shading, cosine, tile_lit));
    for (int l = 0; l < 16; ++l)
      if (t.valid[l]) lit[std::size_t(4 * ty + (l >> 2)) * camera.width + 4 * tx + (l & 3)] = tile_lit[l];
  });
  return rays;
}

void Loop::frame(const Pinhole& target, const std::vector<Photo>& photos, const Shading& shading, bool relight,
                 std::vector<float>& image) const {
  image.assign(std::size_t(target.width) * target.height, 0.f);
  for_each_tile(target, [&](int tx, int ty) {
    TileHits t;
    cast_tile(impl_->scene, target, tx, ty, t);
    std::array<float, 16> cosine{};
    std::array<std::uint8_t, 16> lit{};
    if (relight) cast_shadows(impl_->scene, t, shading, cosine, lit);
    for (int l = 0; l < 16; ++l) {
      if (!hit(t, l)) continue;
      const Eigen::Vector3f toward_view(-t.packet.ray.dir_x[l], -t.packet.ray.dir_y[l], -t.packet.ray.dir_z[l]);
      const float albedo = texture(photos, hit_point(t.packet, l), t.packet.hit.primID[l], toward_view);
      if (std::isnan(albedo)) continue;
      const float light = relight ? shading.a + (lit[l] ? shading.b * cosine[l] : 0.f) : 1.f;
      image[std::size_t(4 * ty + (l >> 2)) * target.width + 4 * tx + (l & 3)] = albedo * light;
    }
  });
}

}  // namespace umbra::bench::reference
