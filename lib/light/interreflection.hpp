#pragma once
// Light bounced off the model (the radiosity the paper names as its next step, seed §5): the sunlit ground lights
// the walls, a wall lights the street. On the sky field's samples, the reflectance ρ (pseudo-albedo over the white
// level), one gather over each sample's hemisphere per bounce (the gather hits of sky_field.hpp), and the
// bounced light in the light model's units: a sample receives B = a·from_sky + b·from_sun on top of a·V +
// b·δ·cosθ. The two parts are kept apart because the fit of a and b needs B for any a and b.
#include <Eigen/Core>
#include <vector>

#include "core/image.hpp"
#include "light/sky_field.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "shadow/sun_disc.hpp"

namespace umbra::light {

// A pseudo-albedo image with its sensor and item buffer (face + 1, 0 = no model), `scale` its white level (the
// pseudo-albedo of a white surface, so that ρ = A / scale).
struct AlbedoView {
  const sensor::Sensor* sensor = nullptr;
  const Image<float>* albedo = nullptr;
  const Image<std::uint32_t>* ids = nullptr;
  double scale = 1;
};

// ρ per sample and channel (samples × channels): the mean over the views that see the sample (its face in the
// item buffer at the pixel it images to); the face's mean where no view sees that sample; where no view sees the
// face, the mean of its object's faces that face the same way (up, down or sideways of `up`), else of its
// object, else of all. Finite, clamped to [0, 1].
std::vector<float> albedo_on_grid(const SurfaceGrid& grid, const mesh::TriangleMesh& mesh,
                                  const std::vector<AlbedoView>& views, int channels,
                                  const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

struct BounceField {
  int channels = 0, bounces = 0;
  std::vector<float> from_sky, from_sun;  // samples × channels, per unit a and unit b
  // Each bounce's own share of them (order k-1: light bounced k times), which sum to from_sky and from_sun. The
  // k-th bounce is of degree k in the reflectance, so a white level W' in place of the W the albedo came from
  // scales it by (W / W')^k: the fit of the white level (white_level.hpp) needs no gather per trial.
  std::vector<std::vector<float>> sky_orders, sun_orders;
  std::vector<std::uint8_t> sunlit;       // δ per sample: 1 where the sample sees the sun
  std::size_t shadow_rays = 0;
  double seconds = 0;
  float at(const std::vector<float>& part, const SurfaceGrid::Weights& w, int c) const {
    const auto k = std::size_t(channels);
    return w.weight[0] * part[w.sample[0] * k + std::size_t(c)] + w.weight[1] * part[w.sample[1] * k + std::size_t(c)] +
           w.weight[2] * part[w.sample[2] * k + std::size_t(c)];
  }
  // The field as it would be with every reflectance times factor[c] (one per channel): order k times factor^k.
  void scale_reflectance(const std::vector<double>& factor);
};

// `bounces` >= 1 gathers; each samples the gather hits' outgoing light ρ·(direct + bounced so far).
// A sun disc makes each sample's direct sunlight its visible share of the disc (shadow/sun_disc.hpp).
BounceField compute_bounce(const raycast::Scene& scene, const SkyField& sky, const std::vector<float>& albedo,
                           int channels, const Eigen::Vector3d& toward_sun, int bounces,
                           const shadow::SunDisc& sun_disc = {}, double relative_offset = 1e-5);

}  // namespace umbra::light
