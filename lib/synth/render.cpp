#include "synth/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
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
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), point = Eigen::Vector3d::Zero();
  std::array<float, kMaxChannels> colour{}, albedo{};
  int source = -1;
  Eigen::Vector2d source_pixel{NAN, NAN};
  std::uint8_t mask = kNoInformation;
  std::uint8_t shade = shadow::kNoModel;
  float cos_incidence = NAN;
};

// A sample that hit nothing yet, field by field: assigning a fresh Sample{} zeroes a temporary with `rep stos`,
// which cost a quarter of the sampling loop's own time.
void clear(Sample& s, float background) {
  s.hit = false;
  s.face = 0;
  s.range = NAN;
  s.normal.setZero();
  s.point.setZero();
  s.colour.fill(background);
  s.albedo.fill(NAN);
  s.source = -1;
  s.source_pixel = Eigen::Vector2d(NAN, NAN);
  s.mask = kNoInformation;
  s.shade = shadow::kNoModel;
  s.cos_incidence = NAN;
}

class Evaluator {
 public:
  Evaluator(const raycast::Scene& scene, const sensor::Sensor& target, const SourceSet& sources,
            const FaceDefaults& defaults, const RenderOptions& options)
      : scene_(scene), target_(target), sources_(sources), defaults_(defaults), options_(options),
        channels_(defaults.channels) {
    if (options.relight) shadow_offset_ = shadow::shadow_ray_offset(scene.mesh(), options.relight->relative_offset);
  }

  int channels() const { return channels_; }

  // The samples at `pixels` (n of them) into `out`, their primary rays cast 16 at a time and then their rays toward
  // the sun 16 at a time. `shadow_rays` counts the latter (per thread: no shared counter here).
  void at(const Eigen::Vector2d* pixels, std::size_t n, Sample* out, LaneCandidates& scratch,
          std::size_t& shadow_rays) const {
    for (std::size_t base = 0; base < n; base += kLanes) {
      const std::size_t lanes = std::min<std::size_t>(kLanes, n - base);
      std::array<Eigen::Vector3d, kLanes> origins, directions;
      std::array<bool, kLanes> asked{}, valid{}, hit{}, toward_sun{}, blocked{};
      std::array<Eigen::Vector2d, kLanes> lane_pixels;
      std::array<std::optional<sensor::WorldRay>, kLanes> rays;
      std::array<std::optional<raycast::Hit>, kLanes> hits;
      for (std::size_t l = 0; l < lanes; ++l) asked[l] = true, lane_pixels[l] = pixels[base + l];
      target_.rays(lane_pixels.data(), asked.data(), kLanes, rays.data());
      for (std::size_t l = 0; l < kLanes; ++l) {
        const auto& ray = rays[l];
        valid[l] = bool(ray);
        origins[l] = ray ? ray->origin : Eigen::Vector3d::Zero();
        directions[l] = ray ? ray->direction : Eigen::Vector3d::UnitZ();
      }
      scene_.intersect16(origins, directions, valid, hits);
      std::array<SurfacePoint, kLanes> points;
      for (std::size_t l = 0; l < lanes; ++l) {
        Sample& s = out[base + l];
        clear(s, float(options_.background));
        scratch[l].clear();
        if (!hits[l]) continue;
        hit[l] = true;
        points[l] = geometry(pixels[base + l], directions[l], *hits[l], origins[l] + hits[l]->distance * directions[l], s);
      }
      gather_candidates(sources_, points, hit, options_.selection, scratch);
      std::array<Eigen::Vector3d, kLanes> normals, xs;
      std::array<Next, kLanes> next;
      next.fill(Next::Done);
      for (std::size_t l = 0; l < lanes; ++l) {
        if (!hit[l]) continue;
        Sample& s = out[base + l];
        next[l] = texture(s, points[l], scratch[l]);
        toward_sun[l] = next[l] == Next::SunRay;
        xs[l] = s.point, normals[l] = s.normal;
      }
      if (options_.relight)
        shadow::blocked_toward_sun16(scene_, xs, normals, toward_sun, options_.relight->toward_sun, shadow_offset_,
                                     blocked);
      for (std::size_t l = 0; l < lanes; ++l)
        if (next[l] != Next::Done) light(out[base + l], next[l] == Next::SunRay, blocked[l], shadow_rays);
    }
  }

 private:
  enum class Next { Done, Light, SunRay };  // what a sample needs after texture()

  // The geometry of a sample that hit face `hit.face` at x, and the surface point the sources are asked about.
  SurfacePoint geometry(const Eigen::Vector2d& pixel, const Eigen::Vector3d& direction, const raycast::Hit& hit,
                        const Eigen::Vector3d& x, Sample& s) const {
    s.hit = true;
    s.face = hit.face;
    s.range = hit.distance;
    s.point = x;
    s.normal = hit.geometric_normal.dot(direction) > 0 ? -hit.geometric_normal : hit.geometric_normal;
    s.mask = 0;
    return surface_point(target_, x, hit.face, s.normal, -direction, pixel, hit.distance, options_.selection);
  }

  // The mapped value of a sample at `point` from the sources that see it (`candidates`). Without a sun its colour is then
  // its value (Done); with one it needs the light (Light), after a ray toward the sun where the face faces it
  // (SunRay).
  Next texture(Sample& s, const SurfacePoint& point, std::vector<Candidate>& candidates) const {
    const auto& sel = options_.selection;
    const Choice choice = choose(sources_, s.face, candidates, sel);
    s.mask = choice.mask;
    if (choice.count > 0) {
      std::array<double, kMaxChannels> v{};
      for (int k = 0; k < choice.count; ++k) {
        const auto& cand = candidates[choice.candidate[k]];
        std::array<float, kMaxChannels> value;
        read_candidate(*sources_[cand.source], cand, point, sel, options_.interpolation, value.data());
        for (int c = 0; c < channels_; ++c) v[c] += choice.weight[k] * value[c];
      }
      for (int c = 0; c < channels_; ++c) s.albedo[c] = float(v[c]);
      s.source = candidates[choice.candidate[0]].source;
      s.source_pixel = candidates[choice.candidate[0]].pixel;
    } else if (sel.defaults && defaults_.seen(s.face)) {
      for (int c = 0; c < channels_; ++c) s.albedo[c] = defaults_.mean[std::size_t(s.face) * channels_ + c];
      s.mask |= kDefaultFilled;
    } else if (sel.defaults) {
      for (int c = 0; c < channels_; ++c) s.albedo[c] = defaults_.global[c];
      s.mask |= kDefaultFilled | kNoInformation;
    } else {
      s.mask |= kNoInformation;
      return Next::Done;  // the background value, with the geometry of the hit
    }
    if (!options_.relight) {
      s.colour = s.albedo;
      return Next::Done;
    }
    const double cosine = s.normal.dot(options_.relight->toward_sun);
    s.cos_incidence = float(cosine);
    s.shade = cosine <= 0 ? shadow::kAttached : shadow::kLit;  // kLit until the ray toward the sun says otherwise
    return cosine > 0 ? Next::SunRay : Next::Light;
  }

  // The light of a relit sample whose texture() is done: `cast` whether it sent a ray toward the sun, `blocked`
  // what the ray met.
  void light(Sample& s, bool cast, bool blocked, std::size_t& shadow_rays) const {
    const Relight& r = *options_.relight;
    const auto& terms = r.light.terms;
    double share = 1;  // of the sun's disc the point sees
    if (cast) {
      ++shadow_rays;
      share = shadow::visible_share(scene_, s.point, s.normal, r.toward_sun, shadow_offset_, terms.sun_disc, blocked,
                                    shadow_rays);
      s.shade = shadow::sun_class(share);
    }
    const bool in_shade = !shadow::sees_sun(s.shade);
    const double cosine = s.normal.dot(r.toward_sun);
    double view = 1.0;
    std::array<float, kMaxChannels> from_sky{}, from_sun{};
    if (r.environment) {
      view = r.environment->visibility(s.face, s.point, s.normal);
      if (r.environment->bounce()) r.environment->bounced(s.face, s.point, from_sky.data(), from_sun.data());
    } else if (terms.sky == "up") {
      view = (1 + s.normal.dot(r.up.normalized())) / 2;
    }
    for (int c = 0; c < channels_; ++c) {
      const auto& l = r.light.channels[r.light.channels.size() == 1 ? 0 : std::size_t(c)];
      const int b = r.environment && r.environment->channels() > c ? c : 0;
      const double bounced = l.a * from_sky[std::size_t(b)] + l.b * from_sun[std::size_t(b)];
      // The sources hold reflectance where the light has a white level: back to image values.
      const double albedo = s.albedo[c] * terms.white_of(std::size_t(c));
      s.colour[c] = float(light::intensity_of(l, albedo, in_shade, in_shade ? 0 : share * cosine, view, bounced));
    }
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
  if (k < 1 || k > 32) throw Error("render: supersampling must be 1..32, got " + std::to_string(k));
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
    if (options.relight->light.terms.needs_field() && !options.relight->environment)
      throw Error("render: the light's terms (sky " + options.relight->light.terms.sky + ", " +
                  std::to_string(options.relight->light.terms.bounces) + " bounces) need their sky field");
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
// A sampler's working memory, one per thread for the whole render: made per band of 8 rows it was 125 rounds of
// allocating, faulting in and handing back some 150 kB for a 1000-pixel-wide frame.
struct SamplerBuffers {
  LaneCandidates scratch;
  std::vector<Eigen::Vector2d> positions;
  std::vector<Sample> samples, upper, lower, centres, cast, grids;
};

class PixelSampler {
 public:
  PixelSampler(const Evaluator& eval, const RenderOptions& options, int width, bool centre_wanted, BandCounts& counts,
               SamplerBuffers& buffers)
      : eval_(eval), options_(options), width_(width), counts_(counts),
        // The pixel-centre sample carries the ground truth; it is one of the k×k samples when k is odd.
        cast_centre_(centre_wanted || options.adaptive || options.supersampling % 2 == 1),
        // k×k grids are cast for this many pixels at a time: packets stay full, the buffer stays small.
        chunk_(std::max(1, 256 / (options.supersampling * options.supersampling))), scratch_(buffers.scratch),
        positions_(buffers.positions), samples_(buffers.samples), upper_(buffers.upper), lower_(buffers.lower),
        centres_(buffers.centres), cast_(buffers.cast), grids_(buffers.grids) {}

  void begin_band(int first_row) {
    if (options_.adaptive) corner_row(first_row, upper_);
  }
  // The row's shared samples: its lower corners (adaptive) and its pixel centres, each row in one batch.
  void begin_row(int y) {
    if (options_.adaptive) corner_row(y + 1, lower_);
    grid_first_ = grid_end_ = 0;
    if (!cast_centre_) return;
    positions_.clear();
    for (int x = 0; x < width_; ++x) positions_.emplace_back(x + 0.5, y + 0.5);
    centres_.resize(std::size_t(width_));
    eval_.at(positions_.data(), positions_.size(), centres_.data(), scratch_, counts_.shadow_rays);
    counts_.rays += std::size_t(width_);
  }
  void end_row() {
    if (options_.adaptive) std::swap(upper_, lower_);
  }

  // The pixel's value into `value`; its centre sample, when one was cast.
  const Sample* pixel(int x, int y, std::array<double, kMaxChannels>& value) {
    centre_ = cast_centre_ ? &centres_[std::size_t(x)] : nullptr;
    pixel_rays_ = cast_centre_ ? 1 : 0;
    const int channels = eval_.channels(), k = options_.supersampling;
    if (!options_.adaptive && k == 1 && centre_) {  // one sample, the centre: its colour is the pixel's
      for (int c = 0; c < channels; ++c) value[c] = double(centre_->colour[c]);
      return centre_;
    }
    if (!options_.adaptive) {
      if (x >= grid_end_) cast_grids(k, x, std::min(x + chunk_, width_), y);
      pixel_rays_ += std::size_t(k * k) - (centre_ && k % 2 == 1 ? 1 : 0);
      const auto first = grids_.begin() + std::ptrdiff_t(x - grid_first_) * k * k;
      samples_.assign(first, first + k * k);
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
        const int side = std::min(n, k);
        cast_grids(side, x, x + 1, y);
        pixel_rays_ += std::size_t(side * side) - (side % 2 == 1 ? 1 : 0);
        samples_.assign(grids_.begin(), grids_.begin() + side * side);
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

  // The rays the last pixel() cast for that pixel alone (an adaptive pixel's corners are shared: not counted).
  std::size_t pixel_rays() const { return pixel_rays_; }

  // The sample whose mask the pixel counts: the centre, else the first of the grid.
  const Sample& reference() const { return centre_ ? *centre_ : samples_.front(); }

 private:
  void corner_row(int cy, std::vector<Sample>& row) {
    positions_.clear();
    for (int cx = 0; cx <= width_; ++cx) positions_.emplace_back(double(cx), double(cy));
    row.resize(positions_.size());
    eval_.at(positions_.data(), positions_.size(), row.data(), scratch_, counts_.shadow_rays);
    counts_.rays += std::size_t(width_) + 1;
  }

  // The n×n grids of pixels [x0, x1) of row y into grids_ (n² samples a pixel, in row-major order), in one batch;
  // an odd grid's middle sample is the pixel's centre, already cast.
  void cast_grids(int n, int x0, int x1, int y) {
    const bool reuse_centre = centre_ && n % 2 == 1;
    positions_.clear();
    for (int x = x0; x < x1; ++x)
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx)
          if (!(reuse_centre && sx == n / 2 && sy == n / 2)) positions_.emplace_back(x + (sx + 0.5) / n, y + (sy + 0.5) / n);
    cast_.resize(positions_.size());
    eval_.at(positions_.data(), positions_.size(), cast_.data(), scratch_, counts_.shadow_rays);
    counts_.rays += positions_.size();
    grids_.clear();
    std::size_t next = 0;
    for (int x = x0; x < x1; ++x)
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx)
          grids_.push_back(reuse_centre && sx == n / 2 && sy == n / 2 ? centres_[std::size_t(x)] : cast_[next++]);
    grid_first_ = x0;
    grid_end_ = x1;
  }

  const Evaluator& eval_;
  const RenderOptions& options_;
  int width_;
  BandCounts& counts_;
  bool cast_centre_;
  int chunk_;
  LaneCandidates& scratch_;
  std::vector<Eigen::Vector2d>& positions_;
  std::vector<Sample> &samples_, &upper_, &lower_, &centres_, &cast_, &grids_;
  int grid_first_ = 0, grid_end_ = 0;  // the pixels whose grids grids_ holds
  const Sample* centre_ = nullptr;
  std::size_t pixel_rays_ = 0;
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
  // Each of k x k samples covers 1/k of the pixel on a side: its footprint filter too.
  RenderOptions per_sample = options;
  per_sample.selection.filter_width /= options.supersampling;
  const Evaluator eval(scene, target, sources, defaults, per_sample);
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
  tbb::enumerable_thread_specific<SamplerBuffers> buffers;
  tbb::parallel_for(tbb::blocked_range<int>(0, h, kBandRows), [&](const tbb::blocked_range<int>& rows) {
    BandCounts counts;
    PixelSampler sampler(eval, options, w, truth.needs_centre(), counts, buffers.local());
    sampler.begin_band(rows.begin());
    std::array<double, kMaxChannels> value{};
    for (int y = rows.begin(); y != rows.end(); ++y) {
      sampler.begin_row(y);
      for (int x = 0; x < w; ++x) {
        const Sample* centre = sampler.pixel(x, y, value);
        for (int c = 0; c < channels; ++c) out.image.at(x, y, c) = float(value[c]);
        counts.count_mask(sampler.reference().mask);
        // Adaptive: a pixel's share of the corners it shares with its neighbours counts as one sample.
        truth.record_samples(x, y, sampler.pixel_rays() + (options.adaptive ? 1 : 0));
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
  // At least one sample a side, spread evenly: an image narrower than the step (1 x 1, 640 x 1) is still sampled.
  const auto samples = [step](int size) { return std::max(1, (size + step - 1) / step); };
  const int columns = samples(target.width()), rows = samples(target.height());
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      const int x = int((i + 0.5) * target.width() / columns), y = int((j + 0.5) * target.height() / rows);
      const auto ray = target.ray({x + 0.5, y + 0.5});
      if (!ray) continue;
      if (const auto hit = scene.intersect(ray->origin, ray->direction))
        points.push_back(ray->origin + hit->distance * ray->direction);
    }
  return points;
}

}  // namespace umbra::synth
