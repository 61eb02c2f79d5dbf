#include "light/scene_fit.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "light/environment.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

namespace {

nlohmann::json round_summary(const LightModel& model, std::size_t pairs) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : model.channels) a.push_back(c.a);
  return {{"a", a}, {"pairs", pairs}};
}

}  // namespace

SceneFit fit_light_in_scene(const raycast::Scene& scene, const std::vector<FitImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const SceneFitOptions& options) {
  if (images.empty()) throw Error("light fit: no image to fit");
  if (options.rounds < 0 || options.rounds > 20) throw Error("light fit: rounds must be in [0, 20]");
  const Eigen::Vector3d unit_up = up.normalized();
  const double cos_theta1 = unit_up.dot(toward_sun.normalized());
  shadow::ShadowOptions shadow_options;
  shadow_options.up = unit_up;
  shadow_options.sun_disc = options.terms.sun_disc;
  std::vector<shadow::ShadowBuffer> shadows;
  for (const auto& i : images) shadows.push_back(shadow::render_shadow_buffer(scene, *i.sensor, toward_sun, shadow_options));
  Environment environment(scene, options.terms, unit_up, options.sky_cache);
  SceneFit out;
  // Each image's terms per pixel under the environment as it stands (refreshed after each change of the bounce
  // field), and the pairs of every image under them.
  const bool with_terms = options.terms.needs_field() || options.terms.sky == "up";
  std::vector<PixelTerms> terms(images.size());
  auto refresh_terms = [&] {
    if (with_terms)
      for (std::size_t k = 0; k < images.size(); ++k) terms[k] = environment.pixel_terms(*images[k].sensor, shadows[k]);
  };
  auto pooled_pairs = [&] {
    std::vector<SamplePair> pairs;
    for (std::size_t k = 0; k < images.size(); ++k) {
      auto p = sample_pairs(*images[k].image, scene.mesh(), shadows[k], unit_up, options.fit, with_terms ? &terms[k] : nullptr);
      pairs.insert(pairs.end(), p.begin(), p.end());
    }
    return pairs;
  };
  auto fit = [&](const std::vector<SamplePair>& pairs) {
    LightModel m = fit_light(pairs, cos_theta1, options.fit);
    m.terms = options.terms;
    return m;
  };
  refresh_terms();
  out.pairs = pooled_pairs();
  out.model = fit(out.pairs);
  out.rounds.push_back(round_summary(out.model, out.pairs.size()));
  if (environment.wants_bounce()) {
    out.converged = false;
    for (int round = 0; round < options.rounds; ++round) {
      std::vector<Image<float>> albedos;
      std::vector<AlbedoView> views;
      for (std::size_t k = 0; k < images.size(); ++k)
        albedos.push_back(pseudo_albedo(*images[k].image, shadows[k], out.model, &terms[k]).filtered);
      for (std::size_t k = 0; k < images.size(); ++k) views.push_back({images[k].sensor, &albedos[k], &shadows[k].ids, 1.0});
      environment.set_albedo(views, images.front().image->channels);
      environment.set_sun(toward_sun);
      refresh_terms();
      const LightModel previous = out.model;
      out.pairs = pooled_pairs();
      out.model = fit(out.pairs);
      // The albedo and the bounced light feed back on a (more a, darker shade albedo, less bounce, more a):
      // halfway steps damp the swing of the plain iteration.
      for (std::size_t c = 0; c < out.model.channels.size(); ++c) {
        auto& l = out.model.channels[c];
        l.a = 0.5 * (l.a + previous.channels[c].a);
        l.b = (1 - l.a) / cos_theta1;
        if (l.single_albedo) l.v = l.a;
      }
      out.rounds.push_back(round_summary(out.model, out.pairs.size()));
      double change = 0;
      for (std::size_t c = 0; c < out.model.channels.size(); ++c)
        change = std::max(change, std::abs(out.model.channels[c].a - previous.channels[c].a));
      log("light fit: round " + std::to_string(round + 1) + " with bounced light, a moved by " + std::to_string(change));
      if (change < options.converged) {
        out.converged = true;
        break;
      }
    }
    if (!out.converged)
      out.model.notes.push_back("the fit with bounced light had not settled after " + std::to_string(options.rounds) +
                                " rounds (a still moved by more than " + std::to_string(options.converged) + ")");
  }
  out.environment = environment.report();
  return out;
}

}  // namespace umbra::light
