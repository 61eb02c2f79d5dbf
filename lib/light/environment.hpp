#pragma once
// The light model's terms beyond the paper's for one scene (light.hpp's LightTerms): the sky field, cast once per
// mesh; the reflectance on it, from pseudo-albedo images; the light bounced under one sun. What the albedo and the
// render ask of them: the sky visibility V and the bounced light B at a surface point or at each pixel of an image.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "light/interreflection.hpp"
#include "light/light.hpp"
#include "light/sky_field.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

class Environment {
 public:
  // Casts the sky field when the terms need one (sky "rays", or bounces); with `cache_dir`, reads it from there
  // when an entry is there and holds (sky_field_cache.hpp), else casts and stores it.
  Environment(const raycast::Scene& scene, const LightTerms& terms, const Eigen::Vector3d& up,
              const std::string& cache_dir = "");

  const LightTerms& terms() const { return terms_; }
  const SkyField* sky() const { return sky_ ? &*sky_ : nullptr; }
  const BounceField* bounce() const { return bounce_ ? &*bounce_ : nullptr; }
  bool wants_bounce() const { return terms_.bounces > 0; }

  // ρ on the sky field's samples from pseudo-albedo images (each over its white level), or given directly.
  void set_albedo(const std::vector<AlbedoView>& views, int channels);
  void set_albedo(std::vector<float> albedo, int channels);
  const std::vector<float>& albedo() const { return albedo_; }
  // The bounced light under this sun, from the albedo set before (does nothing without bounces).
  void set_sun(const Eigen::Vector3d& toward_sun);
  // The bounced light as it would be with every reflectance times factor[c] (a white level W' for the W the
  // albedo was made with: W / W'), and the white level the terms now state.
  void scale_reflectance(const std::vector<double>& factor, const std::vector<double>& white);

  // V at a point of a face, seen from the side of `normal` (unit).
  double visibility(std::uint32_t face, const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const;
  // The bounced light per unit a and unit b at a point of a face, per channel (zero without a bounce field).
  void bounced(std::uint32_t face, const Eigen::Vector3d& point, float* from_sky, float* from_sun) const;
  int channels() const { return channels_; }

  // The same per pixel of an image, at the points its shadow buffer's rays hit; with `orders`, each bounce's
  // share apart too (PixelTerms::sky_orders, sun_orders).
  PixelTerms pixel_terms(const sensor::Sensor& sensor, const shadow::ShadowBuffer& shadow, bool orders = false) const;

  nlohmann::json report() const;

 private:
  const raycast::Scene& scene_;
  LightTerms terms_;
  Eigen::Vector3d up_;
  std::optional<SkyField> sky_;
  std::string sky_origin_ = "cast";  // "cast", "cache" or "cast and cached"
  std::vector<float> albedo_;
  int channels_ = 0;
  std::optional<BounceField> bounce_;
};

}  // namespace umbra::light
