#include "light/scene_albedo.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "light/environment.hpp"

namespace umbra::light {

namespace {

// The median over the pixels of |A_new - A_old| / A_old, a round's change.
double median_change(const Image<float>& before, const Image<float>& after) {
  std::vector<double> changes;
  for (std::size_t i = 0; i < before.pixels.size(); i += 7)
    if (std::isfinite(before.pixels[i]) && std::isfinite(after.pixels[i]) && before.pixels[i] > 1e-6f)
      changes.push_back(std::abs(double(after.pixels[i]) - before.pixels[i]) / before.pixels[i]);
  return changes.empty() ? 0.0 : median(changes);
}

}  // namespace

SceneAlbedo albedo_in_scene(const raycast::Scene& scene, const std::vector<AlbedoImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const LightModel& light,
                            int rounds) {
  if (images.empty()) throw Error("albedo: no image");
  if (rounds < 1 || rounds > 20) throw Error("albedo: rounds must be in [1, 20]");
  SceneAlbedo out;
  shadow::ShadowOptions shadow_options;
  shadow_options.up = up.normalized();
  for (const auto& i : images) out.shadows.push_back(shadow::render_shadow_buffer(scene, *i.sensor, toward_sun, shadow_options));
  const bool extra = light.terms.sky != "none" || light.terms.bounces > 0;
  std::optional<Environment> environment;
  if (extra) environment.emplace(scene, light.terms, shadow_options.up);
  auto pass = [&] {
    out.results.clear();
    out.terms.clear();
    for (std::size_t k = 0; k < images.size(); ++k) {
      out.terms.push_back(environment ? environment->pixel_terms(*images[k].sensor, out.shadows[k]) : PixelTerms{});
      out.results.push_back(pseudo_albedo(*images[k].image, out.shadows[k], light, environment ? &out.terms.back() : nullptr));
    }
  };
  pass();
  for (int round = 0; environment && environment->wants_bounce() && round < rounds; ++round) {
    std::vector<AlbedoView> views;
    for (std::size_t k = 0; k < images.size(); ++k)
      views.push_back({images[k].sensor, &out.results[k].filtered, &out.shadows[k].ids, 1.0});
    environment->set_albedo(views, images.front().image->channels);
    environment->set_sun(toward_sun);
    const auto previous = out.results;
    pass();
    double change = 0;
    for (std::size_t k = 0; k < images.size(); ++k)
      change = std::max(change, median_change(previous[k].albedo, out.results[k].albedo));
    out.round_change.push_back(change);
  }
  out.environment = environment ? environment->report() : light.terms.to_json();
  return out;
}

}  // namespace umbra::light
