#include "light/environment.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "light/sky_field_cache.hpp"

namespace umbra::light {

Environment::Environment(const raycast::Scene& scene, const LightTerms& terms, const Eigen::Vector3d& up,
                         const std::string& cache_dir)
    : scene_(scene), terms_(terms), up_(up.normalized()) {
  if (terms.bounces > 0 && terms.white.empty())
    throw Error("light: bounced light needs the white level (a white surface's image value: --white)");
  if (!terms.needs_field()) return;
  SkyOptions options;
  options.rays = terms.rays;
  options.first_rays = std::min(16, terms.rays);
  options.spacing = terms.spacing;
  options.target_samples = terms.target_samples;
  if (cache_dir.empty()) {
    sky_ = compute_sky_field(scene, options);
    return;
  }
  auto cached = cached_sky_field(scene, options, cache_dir);
  if (!cached.note.empty()) log("warning: " + cached.note);
  sky_ = std::move(cached.field);
  sky_origin_ = cached.from_cache ? "cache" : cached.stored ? "cast and cached" : "cast";
}

void Environment::set_albedo(const std::vector<AlbedoView>& views, int channels) {
  if (!sky_) return;
  set_albedo(albedo_on_grid(sky_->grid, scene_.mesh(), views, channels, up_), channels);
}

void Environment::set_albedo(std::vector<float> albedo, int channels) {
  if (!sky_) return;
  if (albedo.size() != sky_->grid.size() * std::size_t(channels))
    throw Error("light: the albedo on the surface grid has the wrong size");
  albedo_ = std::move(albedo);
  channels_ = channels;
}

void Environment::set_sun(const Eigen::Vector3d& toward_sun) {
  if (!wants_bounce() || !sky_) return;
  if (albedo_.empty()) throw Error("light: the bounced light needs the albedo on the model first");
  bounce_ = compute_bounce(scene_, *sky_, albedo_, channels_, toward_sun.normalized(), terms_.bounces, terms_.sun_disc);
}

void Environment::scale_reflectance(const std::vector<double>& factor, const std::vector<double>& white) {
  if (factor.size() != std::size_t(std::max(channels_, 1))) throw Error("light: one reflectance factor per channel expected");
  terms_.white = white;
  if (bounce_) bounce_->scale_reflectance(factor);
  for (std::size_t i = 0; i < albedo_.size(); ++i)
    albedo_[i] = float(std::clamp(double(albedo_[i]) * factor[i % factor.size()], 0.0, 1.0));
}

double Environment::visibility(std::uint32_t face, const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const {
  if (terms_.sky == "up") return (1 + normal.dot(up_)) / 2;
  if (terms_.sky != "rays" || !sky_) return 1.0;
  const Eigen::Vector2d b = barycentric(scene_.mesh(), face, point);
  return sky_->grid.interpolate(sky_->visibility, sky_->grid.weights(face, b.x(), b.y()));
}

void Environment::bounced(std::uint32_t face, const Eigen::Vector3d& point, float* from_sky, float* from_sun) const {
  if (!bounce_) {
    for (int c = 0; c < std::max(channels_, 1); ++c) from_sky[c] = from_sun[c] = 0;
    return;
  }
  const Eigen::Vector2d b = barycentric(scene_.mesh(), face, point);
  const auto w = sky_->grid.weights(face, b.x(), b.y());
  for (int c = 0; c < channels_; ++c) {
    from_sky[c] = bounce_->at(bounce_->from_sky, w, c);
    from_sun[c] = bounce_->at(bounce_->from_sun, w, c);
  }
}

PixelTerms Environment::pixel_terms(const sensor::Sensor& sensor, const shadow::ShadowBuffer& shadow, bool orders) const {
  PixelTerms out;
  const int w = shadow.ids.width, h = shadow.ids.height;
  if (terms_.sky == "none" && !bounce_) return out;
  out.visibility = Image<float>(w, h, 1, 1.0f);
  if (bounce_) {
    out.from_sky = Image<float>(w, h, channels_, 0.0f);
    out.from_sun = Image<float>(w, h, channels_, 0.0f);
    if (orders) {
      out.sky_orders.assign(bounce_->sky_orders.size(), Image<float>(w, h, channels_, 0.0f));
      out.sun_orders.assign(bounce_->sun_orders.size(), Image<float>(w, h, channels_, 0.0f));
    }
  }
  const auto& mesh = scene_.mesh();
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<float> sky(std::size_t(std::max(channels_, 1))), sun(sky.size());
    for (int x = 0; x < w; ++x) {
      const auto id = shadow.ids.at(x, y);
      if (id == 0 || !std::isfinite(shadow.depth.at(x, y))) continue;
      const auto ray = sensor.ray(Eigen::Vector2d(x + 0.5, y + 0.5));
      if (!ray) continue;
      const Eigen::Vector3d p = ray->origin + double(shadow.depth.at(x, y)) * ray->direction;
      Eigen::Vector3d normal = mesh.face_normal(id - 1);
      if (normal.dot(ray->direction) > 0) normal = -normal;
      out.visibility.at(x, y) = float(visibility(id - 1, p, normal));
      if (!bounce_) continue;
      bounced(id - 1, p, sky.data(), sun.data());
      for (int c = 0; c < channels_; ++c) {
        out.from_sky.at(x, y, c) = sky[std::size_t(c)];
        out.from_sun.at(x, y, c) = sun[std::size_t(c)];
      }
      if (out.sky_orders.empty()) continue;
      const Eigen::Vector2d b = barycentric(mesh, id - 1, p);
      const auto weights = sky_->grid.weights(id - 1, b.x(), b.y());
      for (std::size_t k = 0; k < out.sky_orders.size(); ++k)
        for (int c = 0; c < channels_; ++c) {
          out.sky_orders[k].at(x, y, c) = bounce_->at(bounce_->sky_orders[k], weights, c);
          out.sun_orders[k].at(x, y, c) = bounce_->at(bounce_->sun_orders[k], weights, c);
        }
    }
  });
  return out;
}

nlohmann::json Environment::report() const {
  nlohmann::json j = terms_.to_json();
  if (sky_) {
    double mean = 0;
    for (const float v : sky_->visibility) mean += v;
    j["sky_field"] = {{"samples", sky_->grid.size()}, {"spacing", sky_->grid.spacing}, {"rays", sky_->rays_cast},
                      {"gather_hits", sky_->hits.size()}, {"mean_visibility", sky_->grid.size() ? mean / double(sky_->grid.size()) : 1.0},
                      {"seconds", sky_->seconds}, {"origin", sky_origin_}};
  }
  if (!albedo_.empty()) {
    // The reflectance the bounced light used, per object (means over its samples): a check on the albedo.
    const auto& mesh = scene_.mesh();
    std::map<std::uint32_t, std::pair<std::vector<double>, std::size_t>> per_object;
    for (std::size_t f = 0; f < sky_->grid.faces(); ++f) {
      auto& [sum, count] = per_object[mesh.object_ids.empty() ? 0u : mesh.object_ids[f]];
      sum.resize(std::size_t(channels_), 0.0);
      for (std::size_t s = sky_->grid.first[f]; s < sky_->grid.first[f + 1]; ++s) {
        for (int c = 0; c < channels_; ++c) sum[std::size_t(c)] += albedo_[s * std::size_t(channels_) + std::size_t(c)];
        ++count;
      }
    }
    nlohmann::json objects = nlohmann::json::object();
    for (const auto& [object, entry] : per_object) {
      nlohmann::json mean = nlohmann::json::array();
      for (const double v : entry.first) mean.push_back(entry.second ? v / double(entry.second) : 0.0);
      objects[object < mesh.object_names.size() ? mesh.object_names[object] : std::to_string(object)] = mean;
    }
    j["reflectance_per_object"] = objects;
  }
  if (bounce_) j["bounce_field"] = {{"bounces", bounce_->bounces}, {"shadow_rays", bounce_->shadow_rays}, {"seconds", bounce_->seconds}};
  return j;
}

}  // namespace umbra::light
