#include "synth/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <mutex>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/memory_budget.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::synth {

Layers Layers::parse(const std::string& list) {
  Layers l;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    if (name == "all") {
      const bool displacement = l.displacement;
      l = Layers{true, true, true, true, true, true, true, true, true, true, displacement};
    } else if (name == "depth") l.depth = true;
    else if (name == "normal") l.normal = true;
    else if (name == "face") l.face = true;
    else if (name == "object") l.object = true;
    else if (name == "shading") l.shading = true;
    else if (name == "albedo") l.albedo = true;
    else if (name == "source") l.source = true;
    else if (name == "mask") l.mask = true;
    else if (name == "samples") l.samples = true;
    else if (name == "ground") l.ground = true;
    else if (name == "displacement") l.displacement = true;
    else
      throw Error("ground truth: unknown layer '" + name +
                  "' (expected depth, normal, face, object, shading, albedo, source, mask, samples, ground, "
                  "displacement or all)");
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

void check_options(const FaceDefaults& defaults, const RenderOptions& options) {
  const int k = options.supersampling;
  if (k < 1 || k > 16) throw Error("render: supersampling must be 1..16, got " + std::to_string(k));
  if (options.adaptive && k < 2) throw Error("render: adaptive supersampling needs a most of 2 or more samples per side");
  if (defaults.channels < 1 || defaults.channels > kMaxChannels)
    throw Error("render: the sources have " + std::to_string(defaults.channels) + " channels (1 to 4 supported)");
  if (options.selection.blend < 1 || options.selection.blend > kMaxBlend)
    throw Error("render: blend must be 1.." + std::to_string(kMaxBlend));
  if (options.layers.shading && !options.relight) throw Error("render: the shading layer needs a sun (relighting)");
  if (options.relight) {
    const auto n = options.relight->light.channels.size();
    if (n != 1 && int(n) != defaults.channels)
      throw Error("render: the light has " + std::to_string(n) + " channels, the sources " +
                  std::to_string(defaults.channels));
    const Eigen::Vector3d& sun = options.relight->toward_sun;
    if (!sun.allFinite() || std::abs(sun.norm() - 1) > 1e-9)
      throw Error("render: the direction toward the sun must be a finite unit vector");
  }
}

// Counts over a band of rows (per thread: summed into the result at the end).
struct BandCounts {
  std::size_t rays = 0, shadow_rays = 0, defaults = 0, neighbourhood = 0, tangential = 0, none = 0, refined = 0;
  void count_mask(std::uint8_t mask) {
    if (mask & kDefaultFilled) ++defaults;
    if (mask & kNeighbourhoodFailed) ++neighbourhood;
    if (mask & kTangential) ++tangential;
    if (mask & kNoInformation) ++none;
  }
};

// The samples of the pixels of a band of rows, and each pixel's value: k×k, or adaptive. Adaptive: the pixel
// corners, shared with the neighbours (two rows of them at a time), and the centre detect disagreement; a
// straight edge through a pixel always separates one of its corners from another.
class PixelSampler {
 public:
  PixelSampler(const Evaluator& eval, const RenderOptions& options, int width, bool centre_wanted, BandCounts& counts)
      : eval_(eval), options_(options), width_(width), counts_(counts),
        // The pixel-centre sample carries the ground truth; it is one of the k×k samples when k is odd.
        cast_centre_(centre_wanted || options.adaptive || options.supersampling % 2 == 1) {}

  void begin_band(int first_row) {
    if (options_.adaptive) corner_row(first_row, upper_);
  }
  void begin_row(int y) {
    if (options_.adaptive) corner_row(y + 1, lower_);
  }
  void end_row() {
    if (options_.adaptive) std::swap(upper_, lower_);
  }

  // The pixel's value into `value`; its centre sample, when one was cast.
  const std::optional<Sample>& pixel(int x, int y, std::array<double, kMaxChannels>& value) {
    centre_.reset();
    if (cast_centre_) {
      centre_ = eval_.at({x + 0.5, y + 0.5}, scratch_, counts_.shadow_rays);
      ++counts_.rays;
    }
    const int channels = eval_.channels(), k = options_.supersampling;
    if (!options_.adaptive) {
      grid(k, x, y);
    } else {
      samples_ = {upper_[x], upper_[x + 1], lower_[x], lower_[x + 1], *centre_};
      if (!disagree(samples_, channels, options_)) {
        // Corners and centre agree: their quincunx mean (corners 1/8, centre 1/2) is the pixel's value.
        for (int c = 0; c < channels; ++c)
          value[c] = 0.125 * (samples_[0].colour[c] + samples_[1].colour[c] + samples_[2].colour[c] +
                              samples_[3].colour[c]) + 0.5 * samples_[4].colour[c];
        return centre_;
      }
      ++counts_.refined;
      for (int n = 4;; n *= 2) {
        grid(std::min(n, k), x, y);
        if (n >= k || !disagree(samples_, channels, options_)) break;
      }
    }
    for (int c = 0; c < channels; ++c) {
      double sum = 0;
      for (const auto& s : samples_) sum += s.colour[c];
      value[c] = sum / samples_.size();
    }
    return centre_;
  }

  // The sample whose mask the pixel counts: the centre, else the first of the grid.
  const Sample& reference() const { return centre_ ? *centre_ : samples_.front(); }

 private:
  void corner_row(int cy, std::vector<Sample>& row) {
    row.clear();
    for (int cx = 0; cx <= width_; ++cx) row.push_back(eval_.at({double(cx), double(cy)}, scratch_, counts_.shadow_rays));
    counts_.rays += std::size_t(width_) + 1;
  }

  void grid(int n, int x, int y) {
    samples_.clear();
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        if (centre_ && n % 2 == 1 && sx == n / 2 && sy == n / 2) {
          samples_.push_back(*centre_);
          continue;
        }
        samples_.push_back(eval_.at({x + (sx + 0.5) / n, y + (sy + 0.5) / n}, scratch_, counts_.shadow_rays));
        ++counts_.rays;
      }
  }

  const Evaluator& eval_;
  const RenderOptions& options_;
  int width_;
  BandCounts& counts_;
  bool cast_centre_;
  std::vector<Candidate> scratch_;
  std::vector<Sample> samples_, upper_, lower_;
  std::optional<Sample> centre_;
};

// The ground-truth layers asked for, allocated at the view's size, filled from pixel-centre samples.
class TruthRecorder {
 public:
  TruthRecorder(RenderResult& out, const Layers& layers, const std::vector<std::uint32_t>& objects, int w, int h,
                int channels)
      : out_(out), layers_(layers), objects_(objects), channels_(channels) {
    const auto& L = layers;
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
  }

  // Layers that need the pixel-centre sample even where the sampling would not cast it.
  bool needs_centre() const {
    const auto& L = layers_;
    return L.depth || L.normal || L.face || L.object || L.shading || L.albedo || L.source || L.mask;
  }

  void record_samples(int x, int y, std::size_t count) {
    if (layers_.samples) out_.samples.at(x, y) = std::uint32_t(count);
  }

  void record(int x, int y, const Sample& s) {
    const auto& L = layers_;
    if (L.mask) out_.mask.at(x, y) = s.mask;
    if (!s.hit) return;
    if (L.depth) out_.depth.at(x, y) = float(s.range);
    if (L.normal)
      for (int c = 0; c < 3; ++c) out_.normal.at(x, y, c) = float(s.normal[c]);
    if (L.face) out_.face.at(x, y) = s.face + 1;
    if (L.object) out_.object.at(x, y) = objects_[s.face] + 1;
    if (L.shading) {
      out_.cos_incidence.at(x, y) = s.cos_incidence;
      out_.shadow_mask.at(x, y) = s.shade;
    }
    if (L.albedo)
      for (int c = 0; c < channels_; ++c) out_.albedo.at(x, y, c) = s.albedo[c];
    if (L.source && s.source >= 0) {
      out_.source.at(x, y) = std::uint32_t(s.source + 1);
      out_.source_pixel.at(x, y, 0) = float(s.source_pixel.x());
      out_.source_pixel.at(x, y, 1) = float(s.source_pixel.y());
    }
  }

 private:
  RenderResult& out_;
  const Layers& layers_;
  const std::vector<std::uint32_t>& objects_;
  int channels_;
};

}  // namespace

void check_render_memory(int width, int height, int channels) {
  // The image and every truth layer at once: at most ~200 bytes a pixel beside the channels.
  check_memory(double(width) * height * (8.0 * channels + 200),
               "a " + std::to_string(width) + " x " + std::to_string(height) + " render");
}

RenderResult render_view(const raycast::Scene& scene, const sensor::Sensor& target, const SourceSet& sources,
                         const FaceDefaults& defaults, const RenderOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_options(defaults, options);
  const Evaluator eval(scene, target, sources, defaults, options);
  const int w = target.width(), h = target.height(), channels = eval.channels();
  check_render_memory(w, h, channels);
  RenderResult out;
  out.image = Image<float>(w, h, channels, options.background);
  TruthRecorder truth(out, options.layers, scene.mesh().object_ids, w, h, channels);
  std::mutex merge;
  BandCounts total;

  // Bands of a fixed height: an adaptive band casts its own first row of corners, so the ray counts must not
  // depend on how the scheduler happened to split the rows.
  constexpr int kBandRows = 8;
  tbb::parallel_for(tbb::blocked_range<int>(0, h, kBandRows), [&](const tbb::blocked_range<int>& rows) {
    BandCounts counts;
    PixelSampler sampler(eval, options, w, truth.needs_centre(), counts);
    sampler.begin_band(rows.begin());
    std::array<double, kMaxChannels> value{};
    for (int y = rows.begin(); y != rows.end(); ++y) {
      sampler.begin_row(y);
      for (int x = 0; x < w; ++x) {
        const std::size_t rays_before = counts.rays;
        const auto& centre = sampler.pixel(x, y, value);
        for (int c = 0; c < channels; ++c) out.image.at(x, y, c) = float(value[c]);
        counts.count_mask(sampler.reference().mask);
        // Adaptive: a pixel's share of the corners it shares with its neighbours counts as one sample.
        truth.record_samples(x, y, counts.rays - rays_before + (options.adaptive ? 1 : 0));
        if (centre) truth.record(x, y, *centre);
      }
      sampler.end_row();
    }
    const std::lock_guard<std::mutex> lock(merge);
    total.rays += counts.rays, total.shadow_rays += counts.shadow_rays;
    total.defaults += counts.defaults, total.neighbourhood += counts.neighbourhood;
    total.tangential += counts.tangential, total.none += counts.none, total.refined += counts.refined;
  }, tbb::simple_partitioner());
  out.rays = total.rays;
  out.shadow_rays = total.shadow_rays;
  out.pixels_default = total.defaults, out.pixels_neighbourhood_failed = total.neighbourhood;
  out.pixels_tangential = total.tangential, out.pixels_no_information = total.none;
  out.pixels_refined = total.refined;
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
