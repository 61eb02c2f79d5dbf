#pragma once
// The speed limit umbra is measured against: a minimal Embree 3 + TBB loop doing the same work as umbra's ray
// stages on the same scene, written the way a hand-tuned renderer would be: float throughout, pinhole cameras
// only, 4x4 pixel tiles cast as coherent 16-ray packets, occlusion (any-hit) queries for shadows, photos held
// as float planes. It has none of umbra's generality (camera models, selection criteria, ground truth), which is
// what the ratio of the two measures.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace umbra::bench::reference {

// A pinhole camera in the scene's local (float) frame.
struct Pinhole {
  int width = 0, height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Matrix3f cam_from_world = Eigen::Matrix3f::Identity();
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
};

// A photo the frame is textured from: its camera, its pixels (one float plane) and its item buffer.
struct Photo {
  Pinhole camera;
  const float* pixels = nullptr;
  std::vector<std::uint32_t> ids;  // primitive + 1, 0 = nothing
  std::vector<float> range;
};

struct Shading {
  Eigen::Vector3f toward_sun = Eigen::Vector3f::UnitZ();
  float a = 0.4f, b = 0.8f;  // lit: albedo·(a + b·cosθ); shade: albedo·a
  float offset = 1e-4f;       // shadow rays start this far off the surface
};

class Loop {
 public:
  // Vertices in the local frame; the scene is built with the same flags as umbra's (robust traversal).
  Loop(const std::vector<Eigen::Vector3f>& vertices, const std::vector<std::array<std::uint32_t, 3>>& faces);
  ~Loop();
  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  // Primary rays: per pixel the primitive + 1 (0 = nothing) and the range.
  void item_buffer(const Pinhole& camera, std::vector<std::uint32_t>& ids, std::vector<float>& range) const;
  // Primary rays and one occlusion ray toward the sun per front-lit hit: per pixel 1 where lit.
  std::size_t shadow_buffer(const Pinhole& camera, const Shading& shading, std::vector<std::uint8_t>& lit) const;
  // The whole frame: primary rays, shadow rays (relight only), the photo that sees the point (same primitive
  // in its item buffer) with the view direction closest to the new one, bilinear in it, then the light.
  void frame(const Pinhole& target, const std::vector<Photo>& photos, const Shading& shading, bool relight,
             std::vector<float>& image) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace umbra::bench::reference
