#pragma once
// The light fit over one or more images of a scene under one sun (umbra-fit-light): the pairs of every image
// pooled into one fit, with the terms beyond the paper's. Bounced light depends on the albedo, which depends on
// the light: the fit alternates (fit, pseudo-albedo of every image, albedo on the model, bounced light, fit
// again) for a bounded number of rounds and reports how a moved between them.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/image.hpp"
#include "light/light.hpp"
#include "light/white_level.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::light {

struct FitImage {
  const Image<float>* image = nullptr;  // linear values
  const sensor::Sensor* sensor = nullptr;
  std::string name;                     // the view's (a white level's region names it)
};

struct SceneFitOptions {
  FitOptions fit;
  LightTerms terms;
  int rounds = 12;           // fits with bounced light after the first (which has none)
  double converged = 1e-3;   // rounds stop once a moves less than this in every channel
  std::string sky_cache;     // folder of sky fields (sky_field_cache.hpp); "" casts the field
  // Where the white level comes from when bounces need one: the terms' (Given), or found with the light (Fit, or
  // a fallback the user names; white_level.hpp). Given with terms.white empty and bounces on means Fit.
  WhiteSource white;
  WhiteLevelOptions white_options;
};

struct SceneFit {
  LightModel model;
  std::vector<SamplePair> pairs;  // of the last round
  nlohmann::json rounds = nlohmann::json::array();  // a per channel and pairs, per round
  nlohmann::json environment;     // the sky and bounce fields' sizes and times
  nlohmann::json white;           // how the white level was found, per channel (null where it was given)
  nlohmann::json shadow_edges = nlohmann::json::object();  // per view: the gap its pairs keep from shadow edges
  bool converged = true;
};

// Throws umbra::Error (from fit_light) where no image gives a pair, where a white level's region names no image
// or leaves it.
SceneFit fit_light_in_scene(const raycast::Scene& scene, const std::vector<FitImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const SceneFitOptions& options);

}  // namespace umbra::light
