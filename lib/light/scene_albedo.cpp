#include "light/scene_albedo.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "light/environment.hpp"

namespace umbra::light {

namespace {

// The 90th percentile over the pixels of |A_new - A_old| / A_old, a round's change.
double round_change(const Image<float>& before, const Image<float>& after) {
  std::vector<double> changes;
  for (std::size_t i = 0; i < before.pixels.size(); ++i)
    if (std::isfinite(before.pixels[i]) && std::isfinite(after.pixels[i]) && before.pixels[i] > 1e-3f)
      changes.push_back(std::abs(double(after.pixels[i]) - before.pixels[i]) / before.pixels[i]);
  return changes.empty() ? 0.0 : quantile(changes, 0.9);
}

// Halfway between the albedo the bounce was computed from and the one it gave (either where one is missing).
void damp_towards(Image<float>& fed, const Image<float>& next) {
  for (std::size_t i = 0; i < fed.pixels.size(); ++i) {
    const float a = fed.pixels[i], b = next.pixels[i];
    fed.pixels[i] = std::isfinite(a) && std::isfinite(b) ? 0.5f * (a + b) : std::isfinite(a) ? a : b;
  }
}

}  // namespace

SceneAlbedo albedo_in_scene(const raycast::Scene& scene, const std::vector<AlbedoImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const LightModel& light,
                            const AlbedoRounds& rounds) {
  if (images.empty()) throw Error("albedo: no image");
  if (rounds.most < 1 || rounds.most > 20) throw Error("albedo: rounds must be in [1, 20]");
  SceneAlbedo out;
  shadow::ShadowOptions shadow_options;
  shadow_options.up = up.normalized();
  shadow_options.sun_disc = light.terms.sun_disc;
  for (const auto& i : images) out.shadows.push_back(shadow::render_shadow_buffer(scene, *i.sensor, toward_sun, shadow_options));
  const bool extra = light.terms.sky != "none" || light.terms.bounces > 0;
  std::optional<Environment> environment;
  if (extra) environment.emplace(scene, light.terms, shadow_options.up, rounds.sky_cache);
  auto pass = [&] {
    out.results.clear();
    out.terms.clear();
    for (std::size_t k = 0; k < images.size(); ++k) {
      out.terms.push_back(environment ? environment->pixel_terms(*images[k].sensor, out.shadows[k]) : PixelTerms{});
      out.results.push_back(pseudo_albedo(*images[k].image, out.shadows[k], light, environment ? &out.terms.back() : nullptr));
    }
  };
  pass();
  // The reflectance the bounce is computed from: the first albedo (no bounce yet), then halfway to each next.
  std::vector<Image<float>> fed;
  for (int round = 0; environment && environment->wants_bounce() && round < rounds.most; ++round) {
    for (std::size_t k = 0; k < images.size(); ++k)
      if (round == 0) fed.push_back(out.results[k].filtered);
      else damp_towards(fed[k], out.results[k].filtered);
    std::vector<AlbedoView> views;
    for (std::size_t k = 0; k < images.size(); ++k) views.push_back({images[k].sensor, &fed[k], &out.shadows[k].ids, 1.0});
    environment->set_albedo(views, images.front().image->channels);
    environment->set_sun(toward_sun);
    std::vector<Image<float>> previous;  // the albedo before this round (the rest of the results is made anew)
    for (auto& r : out.results) previous.push_back(std::move(r.albedo));
    pass();
    double change = 0;
    for (std::size_t k = 0; k < images.size(); ++k)
      change = std::max(change, round_change(previous[k], out.results[k].albedo));
    out.round_change.push_back(change);
    out.converged = change <= rounds.converged;
    if (out.converged) break;
  }
  out.environment = environment ? environment->report() : light.terms.to_json();
  return out;
}

}  // namespace umbra::light
