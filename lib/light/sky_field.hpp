#pragma once
// How much of the sky each point of the model sees, and what it sees instead: per sample of a surface grid, the
// cosine-weighted share of rays over its hemisphere that leave the model (V: 1 on open flat ground, about 0.5
// on a wall in the open, less in a street), and where the others land (the gather hits, from which the light
// bounced off the model is summed: interreflection.hpp). Computed once per mesh; what a sun changes is not in it.
#include <cstdint>
#include <vector>

#include "light/surface_grid.hpp"
#include "raycast/scene.hpp"

namespace umbra::light {

struct SkyOptions {
  double spacing = 0;          // of the surface grid (scene units); 0: from target_samples
  std::size_t target_samples = 200000;
  int rays = 64;               // cosine-weighted, stratified, per sample where the sky is partly hidden
  // Adaptive: first this many rays; a sample whose first rays all leave the model (or all hit it) stops there.
  int first_rays = 16;
  double relative_offset = 1e-5;  // ray origins off the surface, relative to the mesh's extent (shadow_buffer.hpp)
};

// One gather ray that met the model: the face and the hit's coordinates on it.
struct GatherHit {
  std::uint32_t face;
  float b1, b2;
};

struct SkyField {
  SurfaceGrid grid;
  std::vector<float> visibility;         // V per sample
  std::vector<std::uint32_t> rays;       // rays cast per sample
  std::vector<std::size_t> hits_first;   // per sample its first gather hit; one past the last at the end
  std::vector<GatherHit> hits;
  std::size_t rays_cast = 0;
  double seconds = 0;
  SkyOptions options;
};

SkyField compute_sky_field(const raycast::Scene& scene, const SkyOptions& options);

// Whether one face's samples in `field` are what compute_sky_field() casts for them (to the bit: the rays are
// fixed by the sample's index): a stored field is checked this way on a few faces before it is used.
bool face_agrees(const raycast::Scene& scene, const SkyField& field, std::size_t face);

// The i-th of `count` cosine-weighted directions over the hemisphere about `normal`, stratified on a square grid
// of about √count per side, jittered and turned by `seed` (the sample): unbiased for (1/π)∫ f cos dω.
Eigen::Vector3d cosine_direction(const Eigen::Vector3d& normal, int i, int count, std::uint64_t seed);

}  // namespace umbra::light
