#pragma once
// The sun measured from where the images are dark, for scenes without shadow tips to pick: the direction whose
// predicted light and shade (attached: faces turned away; cast: a shadow ray blocked) best explains the
// brightness steps of the images. Each pair of neighbouring image samples on one surface that the prediction
// puts on either side of a light/shade boundary adds the log-brightness step lit minus shaded; the score is the
// t statistic of those steps (consistent steps over many pairs beat a few strong ones; albedo edges the
// prediction crosses at random add as much negative as positive). A grid over the sky, then finer grids around
// the best direction (bounded: a fixed number of levels), per image and for all images together.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::shadow {

struct ShadingImage {
  const sensor::Sensor* sensor = nullptr;
  Image<float> luminance;  // linear light (decoded from sRGB for photos), the sensor's size
};

struct ShadingOptions {
  int step = 4;                     // one sample per step x step pixels (block mean)
  double coarse_deg = 5;            // first grid spacing over the sky
  int levels = 3;                   // refinements, each a third of the previous spacing, ±2 spacings around
  double min_elevation_deg = 2;     // above the horizon of `up`
  double relative_offset = 1e-5;    // of the shadow rays (shadow_buffer.hpp)
  double saturation = 0.98;         // samples at or above this share of the image's largest value are left out
};

struct ShadingFit {
  Eigen::Vector3d toward_sun;       // unit, scene frame
  double score = 0;                 // t statistic of the steps at the best direction
  std::size_t boundary_pairs = 0;   // pairs across the predicted boundary there
  double mean_step = 0;             // mean log-brightness step lit - shade
  // Directions within one unit of t of the best (the score's noise): how well the sun is determined.
  double spread_deg = 0;
  std::size_t evaluated = 0;
};

// Throws umbra::Error when no image has samples on the model.
ShadingFit sun_from_shading(const raycast::Scene& scene, const std::vector<ShadingImage>& images,
                            const Eigen::Vector3d& up, const ShadingOptions& options = {});

// umbra-sun --from-shading's report: the fit of each image alone (named by `names`) and of all together, with
// elevations above `up`.
nlohmann::json sun_from_shading_report(const raycast::Scene& scene, const std::vector<ShadingImage>& images,
                                       const std::vector<std::string>& names, const Eigen::Vector3d& up,
                                       const ShadingOptions& options = {});

}  // namespace umbra::shadow
