#include "light/scene_fit.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/statistics.hpp"
#include "light/environment.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

namespace {

using Kind = WhiteSource::Kind;

// The fit's state over its rounds: the images' shadow buffers, the environment, each image's terms per pixel.
class SceneFitter {
 public:
  SceneFitter(const raycast::Scene& scene, const std::vector<FitImage>& images, const Eigen::Vector3d& toward_sun,
              const Eigen::Vector3d& up, const SceneFitOptions& options)
      : scene_(scene), images_(images), toward_sun_(toward_sun), up_(up.normalized()), options_(options),
        source_(resolved_source(options)), terms_(terms_to_start(options, source_)),
        cos_theta1_(up_.dot(toward_sun.normalized())), environment_(scene, terms_, up_, options.sky_cache) {
    shadow::ShadowOptions shadow_options;
    shadow_options.up = up_;
    shadow_options.sun_disc = options.terms.sun_disc;
    for (const auto& i : images) {
      shadows_.push_back(shadow::render_shadow_buffer(scene, *i.sensor, toward_sun, shadow_options));
      // Each image keeps its pairs as far from shadow edges as its own edges are wide, where asked.
      FitOptions o = options.fit;
      if (o.boundary_gap == kAutoGap) {
        edge_widths_.push_back(measure_edge_width(*i.image, scene.mesh(), shadows_.back(), up_, o));
        o.boundary_gap = edge_widths_.back().gap;
      }
      image_options_.push_back(o);
    }
    with_terms_ = terms_.needs_field() || terms_.sky == "up";
    pixel_terms_.resize(images.size());
  }

  SceneFit run();

 private:
  static WhiteSource resolved_source(const SceneFitOptions& o) {
    WhiteSource s = o.white;
    if (s.kind == Kind::Given && s.given.empty()) s.given = o.terms.white;
    if (s.kind == Kind::Given && s.given.empty() && o.terms.bounces > 0) s.kind = Kind::Fit;
    return s;
  }
  // Bounces need a white level to start from; one that is found replaces this one before the first bounce.
  static LightTerms terms_to_start(const SceneFitOptions& o, const WhiteSource& source) {
    LightTerms t = o.terms;
    t.white = source.kind == Kind::Given ? source.given : std::vector<double>{1.0};
    return t;
  }
  bool white_found() const { return source_.kind != Kind::Given && terms_.bounces > 0; }

  void refresh_terms(bool orders) {
    if (with_terms_)
      for (std::size_t k = 0; k < images_.size(); ++k)
        pixel_terms_[k] = environment_.pixel_terms(*images_[k].sensor, shadows_[k], orders);
  }
  std::vector<SamplePair> pooled_pairs() const {
    std::vector<SamplePair> pairs;
    for (std::size_t k = 0; k < images_.size(); ++k) {
      auto p = sample_pairs(*images_[k].image, scene_.mesh(), shadows_[k], up_, image_options_[k], with_terms_ ? &pixel_terms_[k] : nullptr);
      pairs.insert(pairs.end(), p.begin(), p.end());
    }
    return pairs;
  }
  // From the ground's pairs; where the ground has no shadow, from the walls.
  LightModel fit(const std::vector<SamplePair>& pairs, const std::vector<double>& white) const {
    // Before the first bounce, a wall in shade lacks the light the ground sends it: its scatter is not held to the
    // bound there.
    const double most_scatter = environment_.wants_bounce() && !environment_.bounce() ? INFINITY : kMostWallScatter;
    LightModel m = pairs.empty() ? fit_light_from_walls(pooled_walls(), cos_theta1_, most_scatter)
                                 : fit_light(pairs, cos_theta1_, options_.fit);
    if (!pairs.empty() && environment_.bounce() && options_.white_options.joint_ambient) {
      // With the bounced light, the walls' sunlit/shaded albedo ratios hold a too: it is the a both kinds of pairs
      // agree on (the ground's densest half alone leans 2-3% low under a 30-degree sun on the Cycles reference).
      const auto walls = pooled_walls();
      for (std::size_t c = 0; c < m.channels.size() && c < white.size(); ++c) {
        const double a = joint_ambient(pairs, walls, c, cos_theta1_, white[c], white[c]);
        if (!std::isfinite(a)) continue;
        auto& l = m.channels[c];
        l.a = a;
        l.b = (1 - a) / cos_theta1_;
      }
    }
    if (environment_.wants_bounce())
      for (auto& l : m.channels) {
        // The shady line's offset u stands for light the paper's model lacks; the bounced light is that light, so
        // the shade is lit as the sun side's ambient says (u = 0, v = a), not by a second estimate of it.
        l.single_albedo = true;
        l.u = 0;
        l.v = l.a;
      }
    m.terms = options_.terms;
    m.terms.white = white;
    return m;
  }
  std::vector<Image<float>> albedos(const LightModel& model) const {
    std::vector<Image<float>> out;
    for (std::size_t k = 0; k < images_.size(); ++k)
      out.push_back(pseudo_albedo(*images_[k].image, shadows_[k], model, &pixel_terms_[k]).filtered);
    return out;
  }
  std::vector<double> white_from_albedos(const std::vector<Image<float>>& albedos, const std::vector<double>& white) const;
  std::vector<double> white_from_pairs(const std::vector<SamplePair>& pairs, const std::vector<double>& white,
                                       int bootstrap, std::vector<ChannelWhite>* fits = nullptr) const;
  std::vector<WallPair> pooled_walls() const {
    std::vector<WallPair> walls;
    for (std::size_t k = 0; k < images_.size(); ++k) {
      auto w = wall_pairs(*images_[k].image, scene_.mesh(), shadows_[k], up_, image_options_[k], &pixel_terms_[k]);
      walls.insert(walls.end(), w.begin(), w.end());
    }
    return walls;
  }
  void bracket_white(const std::vector<Image<float>>& relative_albedos);
  // The shadow edges' widths in the report, and a note where one could not be measured.
  void report_edges(SceneFit& out) const {
    for (std::size_t k = 0; k < edge_widths_.size(); ++k) {
      out.shadow_edges[images_[k].name.empty() ? std::to_string(k) : images_[k].name] = edge_widths_[k].to_json();
      if (!edge_widths_[k].measured)
        out.model.notes.push_back(images_[k].name + ": too few shadow edges (" + std::to_string(edge_widths_[k].lines) +
                                  " lines) to measure how wide they are; pairs keep " + std::to_string(edge_widths_[k].gap) +
                                  " px from them");
    }
  }
  nlohmann::json white_report(SceneFit& out, const std::vector<double>& white, bool from_pairs) const;
  void set_white(const std::vector<double>& from, const std::vector<double>& to) {
    std::vector<double> factor;
    for (std::size_t c = 0; c < to.size(); ++c) factor.push_back(from[c] / to[c]);
    environment_.scale_reflectance(factor, to);
  }

  const raycast::Scene& scene_;
  const std::vector<FitImage>& images_;
  Eigen::Vector3d toward_sun_, up_;
  const SceneFitOptions& options_;
  WhiteSource source_;
  LightTerms terms_;
  double cos_theta1_;
  Environment environment_;
  std::vector<shadow::ShadowBuffer> shadows_;
  std::vector<FitOptions> image_options_;  // the fit's options per image, its shadow edges' gap resolved
  std::vector<EdgeWidth> edge_widths_;     // where the gap was measured
  bool with_terms_ = false;
  std::vector<PixelTerms> pixel_terms_;
  std::vector<double> bracket_low_, bracket_high_;
};

nlohmann::json round_summary(const LightModel& model, std::size_t pairs) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : model.channels) a.push_back(c.a);
  nlohmann::json j = {{"a", a}, {"pairs", pairs}};
  if (!model.terms.white.empty()) j["white"] = model.terms.white;
  return j;
}

// The fallbacks: the median albedo (relative to `white`) of the sunlit near-horizontal model or of a region,
// over the reflectance the user gives it, is the white level.
std::vector<double> SceneFitter::white_from_albedos(const std::vector<Image<float>>& albedos, const std::vector<double>& white) const {
  const int channels = albedos.front().channels;
  std::vector<std::vector<double>> values(static_cast<std::size_t>(channels));
  const double horizontal = std::cos(options_.fit.horizontal_deg * M_PI / 180);
  bool region_seen = false;
  for (std::size_t k = 0; k < images_.size(); ++k) {
    const auto& albedo = albedos[k];
    const auto& shadow = shadows_[k];
    int x0 = 0, y0 = 0, x1 = albedo.width, y1 = albedo.height;
    if (source_.kind == Kind::Region) {
      if (images_[k].name != source_.view) continue;
      region_seen = true;
      x0 = source_.region[0], y0 = source_.region[1], x1 = source_.region[2], y1 = source_.region[3];
      if (x1 > albedo.width || y1 > albedo.height || x0 < 0 || y0 < 0)
        throw Error(located(source_.view, "", "--white region " + std::to_string(x0) + "," + std::to_string(y0) + "," +
                                                  std::to_string(x1) + "," + std::to_string(y1) + " leaves the " +
                                                  std::to_string(albedo.width) + "x" + std::to_string(albedo.height) + " image"));
    }
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const auto id = shadow.ids.at(x, y);
        if (id == 0) continue;
        if (source_.kind == Kind::Ground &&
            (!shadow::sees_sun(shadow.mask.at(x, y)) || std::abs(scene_.mesh().face_normal(id - 1).dot(up_)) < horizontal))
          continue;
        for (int c = 0; c < channels; ++c)
          if (std::isfinite(albedo.at(x, y, c))) values[std::size_t(c)].push_back(albedo.at(x, y, c));
      }
  }
  if (source_.kind == Kind::Region && !region_seen)
    throw Error("--white region: no view named '" + source_.view + "' among the fit's views");
  std::vector<double> out;
  for (int c = 0; c < channels; ++c) {
    if (values[std::size_t(c)].size() < 10)
      throw Error("--white " + std::string(source_.kind == Kind::Ground ? "ground" : "region") + ": only " +
                  std::to_string(values[std::size_t(c)].size()) + " pixels of the model to take the level from (10 needed)");
    if (source_.reflectance.size() != 1 && source_.reflectance.size() != std::size_t(channels))
      throw Error("--white: " + std::to_string(source_.reflectance.size()) + " reflectances for " + std::to_string(channels) +
                  " channels (one, or one per channel)");
    out.push_back(white[std::size_t(c) % white.size()] * median(values[std::size_t(c)]) / source_.reflectance_of(std::size_t(c)));
  }
  return out;
}

// The bracket of the level's fit, from the albedo relative to sunlit ground: no surface whiter than white (the
// brightest 1% at most 1/0.3 of the level: without the bounce a shaded wall looks far too bright), none of the
// scene's median darker than 2%.
void SceneFitter::bracket_white(const std::vector<Image<float>>& relative_albedos) {
  const int channels = relative_albedos.front().channels;
  for (int c = 0; c < channels; ++c) {
    std::vector<double> v;
    for (std::size_t k = 0; k < images_.size(); ++k)
      for (int y = 0; y < relative_albedos[k].height; ++y)
        for (int x = 0; x < relative_albedos[k].width; ++x) {
          const double a = relative_albedos[k].at(x, y, c);
          if (shadows_[k].ids.at(x, y) != 0 && std::isfinite(a) && a > 0) v.push_back(a);
        }
    if (v.empty()) throw Error("light fit: no pixel of the model has a positive albedo to bracket the white level");
    const double bright = quantile(v, 0.99), middle = median(v);
    bracket_low_.push_back(0.3 * bright);
    bracket_high_.push_back(std::max(middle / 0.02, 4 * bright));
  }
}

std::vector<double> SceneFitter::white_from_pairs(const std::vector<SamplePair>& pairs, const std::vector<double>& white,
                                                  int bootstrap, std::vector<ChannelWhite>* fits) const {
  WhiteLevelOptions o = options_.white_options;
  o.bootstrap = bootstrap;
  std::vector<double> out;
  const auto walls = pooled_walls();
  for (std::size_t c = 0; c < white.size(); ++c) {
    const auto w = fit_white_level(pairs, walls, c, cos_theta1_, white[c], bracket_low_[c], bracket_high_[c], o);
    out.push_back(w.white);
    if (fits) fits->push_back(w);
  }
  return out;
}

// How the level was found; for a fitted one, each channel's profile and uncertainty from the last pairs, with a
// note in the light file where the pairs do not determine it.
nlohmann::json SceneFitter::white_report(SceneFit& out, const std::vector<double>& white, bool from_pairs) const {
  nlohmann::json report = {{"source", source_.describe()}, {"value", white}};
  if (!from_pairs) return report;
  std::vector<ChannelWhite> fits;
  white_from_pairs(out.pairs, white, options_.white_options.bootstrap, &fits);
  nlohmann::json channels = nlohmann::json::array();
  for (std::size_t c = 0; c < fits.size(); ++c) {
    channels.push_back(fits[c].to_json());
    if (!fits[c].determined)
      out.model.notes.push_back("channel " + std::to_string(c) + ": the white level is not determined by the pairs (" +
                                (fits[c].at_bracket_edge ? std::string("best at the bracket's end")
                                                         : "relative uncertainty " + shown(fits[c].relative_sigma)) +
                                "); name a fallback: --white ground:R or --white region:VIEW:x0,y0,x1,y1:R");
  }
  report["channels"] = channels;
  return report;
}

SceneFit SceneFitter::run() {
  SceneFit out;
  refresh_terms(false);
  out.pairs = pooled_pairs();
  out.model = fit(out.pairs, terms_.white);
  if (!environment_.wants_bounce()) {
    out.rounds.push_back(round_summary(out.model, out.pairs.size()));
    out.environment = environment_.report();
    report_edges(out);
    return out;
  }
  const bool from_pairs = white_found() && source_.kind == Kind::Fit;
  std::vector<double> white = terms_.white;
  if (white_found()) {
    // The first level from the albedo relative to sunlit ground (no bounce yet).
    LightModel relative = out.model;
    relative.terms.white.clear();
    relative.terms.bounces = 0;
    const auto relative_albedos = albedos(relative);
    const int channels = relative_albedos.front().channels;
    if (from_pairs) {
      bracket_white(relative_albedos);
      white.clear();
      for (int c = 0; c < channels; ++c) white.push_back(bracket_low_[std::size_t(c)] / 0.3 / 0.9);
    } else {
      white = white_from_albedos(relative_albedos, std::vector<double>(std::size_t(channels), 1.0));
    }
    out.model.terms.white = white;
  }
  out.rounds.push_back(round_summary(out.model, out.pairs.size()));
  out.converged = false;
  for (int round = 0; round < options_.rounds; ++round) {
    const auto round_albedos = albedos(out.model);
    std::vector<AlbedoView> views;
    for (std::size_t k = 0; k < images_.size(); ++k) views.push_back({images_[k].sensor, &round_albedos[k], &shadows_[k].ids, 1.0});
    environment_.set_albedo(views, images_.front().image->channels);
    environment_.set_sun(toward_sun_);
    refresh_terms(from_pairs);
    const LightModel previous = out.model;
    std::vector<double> next = white;
    if (white_found()) {
      // The level the round's albedo and pairs ask for, taken whole: halfway steps (as a's) took twice the rounds
      // to the same level on the Cycles reference (docs/light.md).
      next = from_pairs ? white_from_pairs(pooled_pairs(), white, 0) : white_from_albedos(round_albedos, white);
      set_white(white, next);
      refresh_terms(from_pairs);
    }
    out.pairs = pooled_pairs();
    out.model = fit(out.pairs, next);
    // The albedo and the bounced light feed back on a (more a, darker shade albedo, less bounce, more a):
    // halfway steps damp the swing of the plain iteration.
    for (std::size_t c = 0; c < out.model.channels.size(); ++c) {
      auto& l = out.model.channels[c];
      l.a = 0.5 * (l.a + previous.channels[c].a);
      l.b = (1 - l.a) / cos_theta1_;
      if (l.single_albedo) l.v = l.a;
    }
    out.rounds.push_back(round_summary(out.model, out.pairs.size()));
    double change = 0, white_change = 0;
    for (std::size_t c = 0; c < out.model.channels.size(); ++c)
      change = std::max(change, std::abs(out.model.channels[c].a - previous.channels[c].a));
    for (std::size_t c = 0; c < white.size(); ++c) white_change = std::max(white_change, std::abs(std::log(next[c] / white[c])));
    white = next;
    log("light fit: round " + std::to_string(round + 1) + " with bounced light, a moved by " + std::to_string(change) +
        (white_found() ? ", the white level by " + std::to_string(100 * white_change) + "%" : ""));
    if (change < options_.converged && white_change < options_.converged) {
      out.converged = true;
      break;
    }
  }
  if (!out.converged)
    out.model.notes.push_back("the fit with bounced light had not settled after " + std::to_string(options_.rounds) +
                              " rounds (a or the white level still moved by more than " + std::to_string(options_.converged) + ")");
  if (white_found()) out.white = white_report(out, white, from_pairs);
  out.environment = environment_.report();
  report_edges(out);
  return out;
}

}  // namespace

SceneFit fit_light_in_scene(const raycast::Scene& scene, const std::vector<FitImage>& images,
                            const Eigen::Vector3d& toward_sun, const Eigen::Vector3d& up, const SceneFitOptions& options) {
  if (images.empty()) throw Error("light fit: no image to fit");
  if (options.rounds < 0 || options.rounds > 20) throw Error("light fit: rounds must be in [0, 20]");
  SceneFitter fitter(scene, images, toward_sun, up, options);
  return fitter.run();
}

}  // namespace umbra::light
