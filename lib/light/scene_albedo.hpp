#pragma once
// Pseudo-albedo of one or more images of a scene under one sun (umbra-albedo). With bounced light in the light's
// terms, the albedo and the light bounced off it depend on each other: the albedo of every image gives the
// reflectance on the model, which gives the bounced light, which gives a better albedo, in rounds until the
// albedo settles (a bounded number; damped, since a plain alternation swings where most of a surface's light
// is bounced: deep shade between walls settled by 0.65 a round, and two plain rounds left it 7% dark). Every image adds to the reflectance of the model, so that a wall one photo does not see still
// reflects its own albedo (not the scene's mean) onto what that photo sees.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "light/light.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

struct AlbedoImage {
  const Image<float>* image = nullptr;  // linear values
  const sensor::Sensor* sensor = nullptr;
};

struct SceneAlbedo {
  std::vector<AlbedoResult> results;           // per image
  std::vector<shadow::ShadowBuffer> shadows;   // per image, under the sun
  std::vector<PixelTerms> terms;               // per image; empty images where the light has no extra terms
  nlohmann::json environment;                  // the terms and their fields' sizes and times
  // Per round with bounced light: the largest over the images of the 90th percentile of |ΔA| / A (a median
  // hid the deep shade, the last pixels to settle).
  std::vector<double> round_change;
  bool converged = true;  // the last change was at most AlbedoRounds::converged
};

struct AlbedoRounds {
  int most = 12;            // rounds at most, in [1, 20]
  double converged = 1e-3;  // settled when a round changes A by at most this (relative, 90th percentile)
  std::string sky_cache;    // folder of sky fields (sky_field_cache.hpp); "" casts the field
};

// Throws umbra::Error where the light does not fit the images (channels) or rounds.most is outside [1, 20].
SceneAlbedo albedo_in_scene(const raycast::Scene& scene, const std::vector<AlbedoImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const LightModel& light,
                            const AlbedoRounds& rounds = {});

}  // namespace umbra::light
