#pragma once
// The paper's shadow buffer (section 3.1): per pixel of an image, δ·cosθ (0 in shade, 1 where there is no model,
// the cosine of the sun's incidence otherwise), from one ray toward the sun per visible point; with a sun disc
// (sun_disc.hpp) δ is the share of the disc the point sees, and the mask says lit where all of it is seen,
// penumbra where part of it is. Faces turned
// away from the sun are in their own (attached) shadow without a ray; cast shadow needs the ray.
#include <algorithm>
#include <array>
#include <cstdint>

#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "shadow/sun_disc.hpp"

namespace umbra::shadow {

// kPenumbra: with a sun disc, a point that sees part of it (0 < δ < 1); with a point sun there is none.
enum Mask : std::uint8_t { kLit = 0, kAttached = 1, kCast = 2, kNoModel = 3, kPenumbra = 4 };

// The class of a point facing the sun that sees `share` of its disc.
inline Mask sun_class(double share) { return share >= 1 ? kLit : share > 0 ? kPenumbra : kCast; }
// Whether the sun reaches the point at all (lit or penumbra): δ·cosθ then holds its light.
inline bool sees_sun(std::uint8_t mask) { return mask == kLit || mask == kPenumbra; }

struct ShadowBuffer {
  Image<float> delta_cos;        // δ·cosθ
  Image<float> cos_incidence;    // cosθ (NaN without model), whether lit or not
  Image<float> cos_up;           // cosine between the seen face's normal and up (NaN without model)
  Image<std::uint8_t> mask;      // Mask per pixel
  Image<std::uint32_t> ids;      // the item buffer of the same rays (face + 1, 0 = no model)
  Image<float> depth;            // and its depth along the ray (NaN = no model)
  std::size_t shadow_rays = 0;
  double offset = 0;                 // how far shadow rays start off the surface (scene units)
  double seconds = 0;
};

struct ShadowOptions {
  // Shadow rays start this far off the surface, relative to the scene's extent: far enough that float hits of
  // the surface itself (about 1e-7 of the coordinates' magnitude around the local origin) are not taken for a
  // shadow (acne), near enough that thin gaps still let light through (leaks).
  double relative_offset = 1e-5;
  Eigen::Vector3d up{0, 0, 1};  // the scene's up, for cos_up
  SunDisc sun_disc;             // a point by default
  // Where non-null, only the pixels it marks (non-zero) are cast; the others are left as seeing no model. A
  // registration's refinement re-renders only the band where its edges can be (register/multi_view.cpp).
  const Image<std::uint8_t>* cast_only = nullptr;
};

// How far shadow rays start off the surface: relative_offset times the extent of the mesh's bounds.
double shadow_ray_offset(const mesh::TriangleMesh& mesh, double relative_offset);
// Whether a surface point (normal on the side it is seen from, facing the sun) has the model between it and
// the sun: the one shadow ray of a cast-shadow test.
inline bool blocked_toward_sun(const raycast::Scene& scene, const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                               const Eigen::Vector3d& toward_sun, double offset) {
  return scene.occluded(point + offset * normal, toward_sun, offset);
}
// The same test for up to 16 points at once (Embree's packet path); `blocked` is false on the lanes not `tested`.
inline void blocked_toward_sun16(const raycast::Scene& scene, const std::array<Eigen::Vector3d, 16>& points,
                                 const std::array<Eigen::Vector3d, 16>& normals, const std::array<bool, 16>& tested,
                                 const Eigen::Vector3d& toward_sun, double offset, std::array<bool, 16>& blocked) {
  blocked.fill(false);
  if (std::find(tested.begin(), tested.end(), true) == tested.end()) return;
  std::array<Eigen::Vector3d, 16> origins, suns;
  for (std::size_t l = 0; l < 16; ++l) origins[l] = tested[l] ? Eigen::Vector3d(points[l] + offset * normals[l]) : Eigen::Vector3d::Zero();
  suns.fill(toward_sun);
  scene.occluded16(origins, suns, tested, offset, blocked);
}

// toward_sun: unit direction toward the sun in the scene's frame.
ShadowBuffer render_shadow_buffer(const raycast::Scene& scene, const sensor::Sensor& sensor,
                                  const Eigen::Vector3d& toward_sun, const ShadowOptions& options = {});

// The item buffer (one ray a pixel, range depth) the shadow buffer's primary rays make: a caller that needs both
// casts the sensor's rays once (an RPC view's rays are most of a render's cost).
raycast::ItemBuffer item_buffer_of(const ShadowBuffer& shadows);

}  // namespace umbra::shadow
