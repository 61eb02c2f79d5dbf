#pragma once
// Item buffer and depth of one camera: per pixel the face seen through it (0 = nothing, else face index + 1,
// as in the paper) and how far it is. Rays from any camera model, TBB over rows, Embree packets of 16 rays.
#include <cstdint>

#include "camera/camera.hpp"
#include "core/rigid.hpp"
#include "core/image.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::raycast {

enum class DepthKind {
  Range,  // distance from the camera centre along the ray (defined for every model, fisheye beyond 90 degrees too)
  Z,      // z in the camera frame (the depth maps of stereo and MVS for perspective cameras; central sensors only)
};

struct ItemBufferOptions {
  int supersampling = 1;  // k: k x k samples per pixel; the pixel gets the face most samples see
  DepthKind depth = DepthKind::Range;
  bool packets = true;  // Embree 16-ray packets; off: one ray at a time (for benchmarks)
  // One ray a pixel, then k×k (k = supersampling) only on pixels whose 4 neighbours do not all show their face.
  bool adaptive = false;
  // Where non-null (one ray a pixel only): only the pixels it marks (non-zero) are cast, the others show nothing.
  // A registration's residual renders cast only the band where the model's boundaries can be.
  const Image<std::uint8_t>* cast_only = nullptr;
};

struct ItemBuffer {
  Image<std::uint32_t> ids;  // face index + 1, 0 where nothing is visible
  Image<float> depth;        // NaN where nothing is visible
  std::size_t rays = 0;
  std::size_t pixels_without_ray = 0;  // pixels the camera model cannot invert (beyond a fold)
  std::size_t pixels_refined = 0;      // adaptive: pixels that got k×k samples
  double seconds = 0;
};

ItemBuffer render_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options = {});
ItemBuffer render_item_buffer(const Scene& scene, const camera::Camera& camera, const Rigid3& cam_from_world,
                              const ItemBufferOptions& options = {});

}  // namespace umbra::raycast
