#include "synth/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::synth {

Layers Layers::parse(const std::string& list) {
  Layers l;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    if (name == "all") {
      l = Layers{true, true, true, true, true, true, true, true, true};
    } else if (name == "depth") l.depth = true;
    else if (name == "normal") l.normal = true;
    else if (name == "face") l.face = true;
    else if (name == "object") l.object = true;
    else if (name == "shading") l.shading = true;
    else if (name == "albedo") l.albedo = true;
    else if (name == "source") l.source = true;
    else if (name == "mask") l.mask = true;
    else if (name == "samples") l.samples = true;
    else
      throw Error("ground truth: unknown layer '" + name +
                  "' (expected depth, normal, face, object, shading, albedo, source, mask, samples or all)");
  }
  return l;
}

namespace {

constexpr int kMaxChannels = 4;

struct Sample {
  bool hit = false;
  std::uint32_t face = 0;
  double range = NAN;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::array<float, kMaxChannels> colour{}, albedo{};
  int source = -1;
  Eigen::Vector2d source_pixel{NAN, NAN};
  std::uint8_t mask = kNoInformation;
  std::uint8_t shade = shadow::kNoModel;
  float cos_incidence = NAN;
};

class Evaluator {
 public:
  Evaluator(const raycast::Scene& scene, const sensor::Sensor& target, const SourceSet& sources,
            const FaceDefaults& defaults, const RenderOptions& options)
      : scene_(scene), target_(target), sources_(sources), defaults_(defaults), options_(options),
        channels_(defaults.channels) {
    if (options.relight) shadow_offset_ = shadow::shadow_ray_offset(scene.mesh(), options.relight->relative_offset);
  }

  int channels() const { return channels_; }

  // `shadow_rays` counts the rays toward the sun this sample casts (per thread: no shared counter here).
  Sample at(const Eigen::Vector2d& pixel, std::vector<Candidate>& scratch, std::size_t& shadow_rays) const {
    Sample s;
    s.colour.fill(options_.background);
    s.albedo.fill(NAN);
    const auto ray = target_.ray(pixel);
    if (!ray) return s;
    const auto hit = scene_.intersect(ray->origin, ray->direction);
    if (!hit) return s;
    s.hit = true;
    s.face = hit->face;
    s.range = hit->distance;
    s.normal = hit->geometric_normal.dot(ray->direction) > 0 ? -hit->geometric_normal : hit->geometric_normal;
    s.mask = 0;
    const Eigen::Vector3d x = ray->origin + hit->distance * ray->direction;
    const auto& sel = options_.selection;
    const double footprint = sel.blend > 1 && sel.resolution_weight > 0
                                 ? pixel_footprint(target_, x, pixel, -ray->direction, hit->distance)
                                 : NAN;
    scratch.clear();
    gather_candidates(sources_, x, hit->face, s.normal, -ray->direction, footprint, sel, scratch);
    const Choice choice = choose(scratch, sel);
    s.mask = choice.mask;
    if (choice.count > 0) {
      for (int c = 0; c < channels_; ++c) {
        double v = 0;
        for (int k = 0; k < choice.count; ++k) {
          const auto& cand = scratch[choice.candidate[k]];
          v += choice.weight[k] * sources_[cand.source]->bilinear(cand.pixel, c);
        }
        s.albedo[c] = float(v);
      }
      s.source = scratch[choice.candidate[0]].source;
      s.source_pixel = scratch[choice.candidate[0]].pixel;
    } else if (sel.defaults && defaults_.seen(hit->face)) {
      for (int c = 0; c < channels_; ++c) s.albedo[c] = defaults_.mean[std::size_t(hit->face) * channels_ + c];
      s.mask |= kDefaultFilled;
    } else if (sel.defaults) {
      for (int c = 0; c < channels_; ++c) s.albedo[c] = defaults_.global[c];
      s.mask |= kDefaultFilled | kNoInformation;
    } else {
      s.mask |= kNoInformation;
      return s;  // the background value, with the geometry of the hit
    }
    if (!options_.relight) {
      s.colour = s.albedo;
      return s;
    }
    const Relight& r = *options_.relight;
    const double cosine = s.normal.dot(r.toward_sun);
    s.cos_incidence = float(cosine);
    if (cosine <= 0) {
      s.shade = shadow::kAttached;
    } else {
      ++shadow_rays;
      s.shade = shadow::blocked_toward_sun(scene_, x, s.normal, r.toward_sun, shadow_offset_) ? shadow::kCast
                                                                                               : shadow::kLit;
    }
    const bool in_shade = s.shade != shadow::kLit;
    const double view = r.sky_view ? (1 + s.normal.dot(r.up.normalized())) / 2 : 1.0;
    for (int c = 0; c < channels_; ++c) {
      const auto& l = r.light.channels[r.light.channels.size() == 1 ? 0 : std::size_t(c)];
      s.colour[c] = float(light::intensity_of(l, s.albedo[c], in_shade, in_shade ? 0 : cosine, view));
    }
    return s;
  }

 private:
  const raycast::Scene& scene_;
  const sensor::Sensor& target_;
  const SourceSet& sources_;
  const FaceDefaults& defaults_;
  const RenderOptions& options_;
  int channels_;
  double shadow_offset_ = 0;
};

bool disagree(const std::vector<Sample>& samples, int channels, const RenderOptions& o) {
  const Sample& first = samples.front();
  for (const auto& s : samples) {
    if (s.hit != first.hit || s.face != first.face) {
      // Different faces of one smooth surface agree when their depth and colour do; a silhouette does not.
      if (s.hit != first.hit) return true;
      if (std::abs(s.range - first.range) > o.depth_tolerance * std::min(s.range, first.range)) return true;
    }
    for (int c = 0; c < channels; ++c)
      if (std::abs(s.colour[c] - first.colour[c]) > o.colour_tolerance) return true;
  }
  return false;
}

}  // namespace

RenderResult render_view(const raycast::Scene& scene, const sensor::Sensor& target, const SourceSet& sources,
                         const FaceDefaults& defaults, const RenderOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int k = options.supersampling;
  if (k < 1 || k > 16) throw Error("render: supersampling must be 1..16, got " + std::to_string(k));
  if (options.adaptive && k < 2) throw Error("render: adaptive supersampling needs a most of 2 or more samples per side");
  if (defaults.channels < 1 || defaults.channels > kMaxChannels)
    throw Error("render: the sources have " + std::to_string(defaults.channels) + " channels (1 to 4 supported)");
  if (options.selection.blend < 1 || options.selection.blend > kMaxBlend)
    throw Error("render: blend must be 1.." + std::to_string(kMaxBlend));
  const auto& L = options.layers;
  if (L.shading && !options.relight) throw Error("render: the shading layer needs a sun (relighting)");
  if (options.relight) {
    const auto n = options.relight->light.channels.size();
    if (n != 1 && int(n) != defaults.channels)
      throw Error("render: the light has " + std::to_string(n) + " channels, the sources " +
                  std::to_string(defaults.channels));
  }
  const Evaluator eval(scene, target, sources, defaults, options);
  const int w = target.width(), h = target.height(), channels = eval.channels();
  RenderResult out;
  out.image = Image<float>(w, h, channels, options.background);
  if (L.depth) out.depth = Image<float>(w, h, 1, NAN);
  if (L.normal) out.normal = Image<float>(w, h, 3, NAN);
  if (L.face) out.face = Image<std::uint32_t>(w, h, 1, 0);
  if (L.object) out.object = Image<std::uint32_t>(w, h, 1, 0);
  if (L.shading) {
    out.cos_incidence = Image<float>(w, h, 1, NAN);
    out.shadow_mask = Image<std::uint8_t>(w, h, 1, shadow::kNoModel);
  }
  if (L.albedo) out.albedo = Image<float>(w, h, channels, NAN);
  if (L.source) {
    out.source = Image<std::uint32_t>(w, h, 1, 0);
    out.source_pixel = Image<float>(w, h, 2, NAN);
  }
  if (L.mask) out.mask = Image<std::uint8_t>(w, h, 1, kNoInformation);
  if (L.samples) out.samples = Image<std::uint32_t>(w, h, 1, 0);
  const bool any_layer = L.depth || L.normal || L.face || L.object || L.shading || L.albedo || L.source || L.mask;
  const auto& objects = scene.mesh().object_ids;
  std::atomic<std::size_t> rays{0}, shadow_rays{0};
  std::atomic<std::size_t> n_default{0}, n_neighbourhood{0}, n_tangential{0}, n_none{0}, n_refined{0};

  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Candidate> scratch;
    std::vector<Sample> samples;
    std::size_t local_rays = 0, local_shadow = 0, d = 0, nb = 0, t = 0, none = 0, refined = 0;
    // Adaptive: the pixel corners, shared with the neighbours (two rows of them at a time), and the centre
    // detect disagreement; a straight edge through a pixel always separates one of its corners from another.
    std::vector<Sample> upper, lower;
    auto corner_row = [&](int cy, std::vector<Sample>& row) {
      row.clear();
      for (int cx = 0; cx <= w; ++cx) row.push_back(eval.at({double(cx), double(cy)}, scratch, local_shadow));
      local_rays += std::size_t(w) + 1;
    };
    if (options.adaptive) corner_row(rows.begin(), upper);
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (options.adaptive) corner_row(y + 1, lower);
      for (int x = 0; x < w; ++x) {
        // The pixel-centre sample carries the ground truth; it is one of the k×k samples when k is odd.
        const bool centre_in_grid = options.adaptive || k % 2 == 1;
        const std::size_t rays_before = local_rays;
        std::optional<Sample> centre;
        if (any_layer || centre_in_grid) {
          centre = eval.at({x + 0.5, y + 0.5}, scratch, local_shadow);
          ++local_rays;
        }
        auto grid = [&](int n) {
          samples.clear();
          for (int sy = 0; sy < n; ++sy)
            for (int sx = 0; sx < n; ++sx) {
              if (centre && n % 2 == 1 && sx == n / 2 && sy == n / 2) {
                samples.push_back(*centre);
                continue;
              }
              samples.push_back(eval.at({x + (sx + 0.5) / n, y + (sy + 0.5) / n}, scratch, local_shadow));
              ++local_rays;
            }
        };
        std::array<double, kMaxChannels> value{};
        bool quincunx = false;
        if (!options.adaptive) {
          grid(k);
        } else {
          samples = {upper[x], upper[x + 1], lower[x], lower[x + 1], *centre};
          quincunx = !disagree(samples, channels, options);
          if (quincunx) {
            // Corners and centre agree: their quincunx mean (corners 1/8, centre 1/2) is the pixel's value.
            for (int c = 0; c < channels; ++c)
              value[c] = 0.125 * (samples[0].colour[c] + samples[1].colour[c] + samples[2].colour[c] +
                                  samples[3].colour[c]) + 0.5 * samples[4].colour[c];
          } else {
            ++refined;
            for (int n = 4;; n *= 2) {
              grid(std::min(n, k));
              if (n >= k || !disagree(samples, channels, options)) break;
            }
          }
        }
        if (!quincunx)
          for (int c = 0; c < channels; ++c) {
            double sum = 0;
            for (const auto& s : samples) sum += s.colour[c];
            value[c] = sum / samples.size();
          }
        for (int c = 0; c < channels; ++c) out.image.at(x, y, c) = float(value[c]);
        const Sample& ref = centre ? *centre : samples.front();
        if (ref.mask & kDefaultFilled) ++d;
        if (ref.mask & kNeighbourhoodFailed) ++nb;
        if (ref.mask & kTangential) ++t;
        if (ref.mask & kNoInformation) ++none;
        // Adaptive: a pixel's share of the corners it shares with its neighbours counts as one sample.
        if (L.samples) out.samples.at(x, y) = std::uint32_t(local_rays - rays_before + (options.adaptive ? 1 : 0));
        if (!centre) continue;
        const Sample& s = *centre;
        if (L.mask) out.mask.at(x, y) = s.mask;
        if (!s.hit) continue;
        if (L.depth) out.depth.at(x, y) = float(s.range);
        if (L.normal)
          for (int c = 0; c < 3; ++c) out.normal.at(x, y, c) = float(s.normal[c]);
        if (L.face) out.face.at(x, y) = s.face + 1;
        if (L.object) out.object.at(x, y) = objects[s.face] + 1;
        if (L.shading) {
          out.cos_incidence.at(x, y) = s.cos_incidence;
          out.shadow_mask.at(x, y) = s.shade;
        }
        if (L.albedo)
          for (int c = 0; c < channels; ++c) out.albedo.at(x, y, c) = s.albedo[c];
        if (L.source && s.source >= 0) {
          out.source.at(x, y) = std::uint32_t(s.source + 1);
          out.source_pixel.at(x, y, 0) = float(s.source_pixel.x());
          out.source_pixel.at(x, y, 1) = float(s.source_pixel.y());
        }
      }
      if (options.adaptive) std::swap(upper, lower);
    }
    rays += local_rays;
    shadow_rays += local_shadow;
    n_default += d, n_neighbourhood += nb, n_tangential += t, n_none += none, n_refined += refined;
  });
  out.rays = rays;
  out.shadow_rays = shadow_rays;
  out.pixels_default = n_default, out.pixels_neighbourhood_failed = n_neighbourhood;
  out.pixels_tangential = n_tangential, out.pixels_no_information = n_none, out.pixels_refined = n_refined;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::vector<Eigen::Vector3d> visible_points(const raycast::Scene& scene, const sensor::Sensor& target, int step) {
  std::vector<Eigen::Vector3d> points;
  step = std::max(step, 1);
  for (int y = step / 2; y < target.height(); y += step)
    for (int x = step / 2; x < target.width(); x += step) {
      const auto ray = target.ray({x + 0.5, y + 0.5});
      if (!ray) continue;
      if (const auto hit = scene.intersect(ray->origin, ray->direction))
        points.push_back(ray->origin + hit->distance * ray->direction);
    }
  return points;
}

}  // namespace umbra::synth
