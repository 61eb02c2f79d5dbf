#pragma once
// A relit image and a pseudo-albedo scored against a reference of known light (a path tracer's render and albedo
// pass): by class of pixel, since the light model's errors live in some classes only. A relit view's pixels are
// sunlit or in shade under the new sun, and were sunlit or in shade under the sources' sun; a pseudo-albedo's are
// sunlit or in shade in its own image. Pixels within `edge_radius` of a change of face-plane, object or shadow
// state are left out: there the texture mapping's registration, not the light, decides.
#include <cstdint>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::eval {

struct ClassScore {
  std::size_t pixels = 0;
  double rmse = NAN, psnr_db = NAN, mae = NAN;  // over all channels; PSNR against the peak (linear values)
  // PSNR of both images as 8-bit sRGB, the peak (a white sunlit surface) at 255: the error a viewer sees, which
  // weighs shade more than linear values do.
  double psnr_srgb8_db = NAN;
  std::vector<double> median_ratio;            // per channel: median of scored / reference (1: no bias)
  nlohmann::json to_json() const;
};

struct RelightScore {
  ClassScore sunlit, shade;                  // under the new sun
  ClassScore sunlit_was_sunlit, sunlit_was_shade, shade_was_sunlit, shade_was_shade;
  ClassScore all;
  std::size_t edge_pixels = 0;               // left out
  std::size_t unmapped_pixels = 0;           // left out
  nlohmann::json to_json() const;
};

struct AlbedoScore {
  ClassScore sunlit, shade, all;
  std::size_t edge_pixels = 0;
  nlohmann::json to_json() const;
};

// Per pixel, what the scores need of the view's geometry: its item buffer (face + 1, 0: none), the shadow masks
// (shadow::Mask) under the suns, and each face's plane (faces of one plane count as one surface for the edges).
struct ViewClasses {
  Image<std::uint32_t> surface;  // a surface label per pixel (0: no model); edges are where it changes
  Image<std::uint8_t> mask;      // shadow::Mask under the image's sun
  Image<std::uint8_t> old_mask;  // relight: under the sources' sun (empty for an albedo)
  Image<std::uint8_t> unmapped;  // non-zero where the image has no value of its own (a render's default-filled
                                 // pixels, no source sees them): left out; empty: none
};

// The classes of a view's pixels from the model: its item buffer, surfaces (faces of one object and one plane
// share a label), and the shadow masks under `toward_sun` and, for a relight, `old_sun` (the sources' sun).
ViewClasses view_classes(const raycast::Scene& scene, const sensor::Sensor& sensor, const Eigen::Vector3d& toward_sun,
                         const std::optional<Eigen::Vector3d>& old_sun);

// Throws umbra::Error when sizes or channels differ. `peak`: the value of a white sunlit surface in both images
// (the PSNRs' peak, and 255 in their 8-bit sRGB encoding).
RelightScore score_relight(const Image<float>& relit, const Image<float>& reference, const ViewClasses& classes,
                           int edge_radius = 1, double peak = 1);
// A relit view's error split in two, where the reference has an albedo pass of the same camera and the render
// its albedo layer (the pseudo-albedo it mapped): `light_only` is umbra's light on the reference's albedo
// (relit / albedo layer x reference albedo), `albedo_only` umbra's mapped albedo under the reference's light
// (albedo layer x reference / reference albedo). Scored like the relit view, they say whether the light model or
// the albedo (its estimate in the sources, and their mapping into the view) limits a class. NaN where either
// albedo is below 1e-3. Throws umbra::Error when sizes or channels differ.
struct RelightParts {
  Image<float> light_only, albedo_only;
};
RelightParts split_relight(const Image<float>& relit, const Image<float>& albedo_layer, const Image<float>& reference,
                           const Image<float>& reference_albedo);

AlbedoScore score_albedo(const Image<float>& albedo, const Image<float>& reference, const ViewClasses& classes,
                         int edge_radius = 1);

}  // namespace umbra::eval
