#include "synth/sources.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/robust.hpp"
#include "core/statistics.hpp"
#include "sensor/view_sensor.hpp"
#include "io/image.hpp"
#include "io/view_files.hpp"
#include "raycast/item_buffer_cache.hpp"

namespace umbra::synth {

namespace {

// Bilinear interpolation of every channel at a pixel position, clamped at the border; value(stored) is a stored
// value as float.
template <typename T, typename Value>
void bilinear_of(const Image<T>& im, const Eigen::Vector2d& pixel, const Value& value, double* out) {
  const int width = im.width, height = im.height, channels = im.channels;
  const double fx = std::clamp(pixel.x() - 0.5, 0.0, double(width - 1));
  const double fy = std::clamp(pixel.y() - 0.5, 0.0, double(height - 1));
  const int x0 = int(fx), y0 = int(fy);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const double tx = fx - x0, ty = fy - y0;
  const std::size_t stride = std::size_t(width) * channels;
  const T* r0 = im.pixels.data() + y0 * stride;
  const T* r1 = im.pixels.data() + y1 * stride;
  const std::size_t c0 = std::size_t(x0) * channels, c1 = std::size_t(x1) * channels;
  for (int c = 0; c < channels; ++c) {
    const double top = (1 - tx) * value(r0[c0 + c]) + tx * value(r0[c1 + c]);
    const double bottom = (1 - tx) * value(r1[c0 + c]) + tx * value(r1[c1 + c]);
    out[c] = (1 - ty) * top + ty * bottom;
  }
}

// Catmull-Rom's weights of the four pixels around a position t in [0, 1) past the second.
void catmull_rom_weights(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

// Catmull-Rom of every channel, the weights and clamped taps made once for all of them.
template <typename T, typename Value>
void bicubic_of(const Image<T>& im, const Eigen::Vector2d& pixel, const Value& value, double* out) {
  const int width = im.width, height = im.height, channels = im.channels;
  const double fx = std::clamp(pixel.x() - 0.5, 0.0, double(width - 1));
  const double fy = std::clamp(pixel.y() - 0.5, 0.0, double(height - 1));
  const int x0 = int(fx), y0 = int(fy);
  double wx[4], wy[4];
  catmull_rom_weights(fx - x0, wx);
  catmull_rom_weights(fy - y0, wy);
  std::size_t column[4], row[4];  // the taps' offsets in the interleaved pixels, clamped to the image
  for (int i = 0; i < 4; ++i) {
    column[i] = std::size_t(std::clamp(x0 - 1 + i, 0, width - 1)) * channels;
    row[i] = std::size_t(std::clamp(y0 - 1 + i, 0, height - 1)) * width * channels;
  }
  for (int c = 0; c < channels; ++c) {
    const T* p = im.pixels.data() + c;
    double v = 0;
    for (int j = 0; j < 4; ++j) {
      double along = 0;
      for (int i = 0; i < 4; ++i) along += wx[i] * value(p[row[j] + column[i]]);
      v += wy[j] * along;
    }
    // Clamped to the 2 x 2 nearest (rows y0 and min(y0 + 1, h - 1), columns x0 and min(x0 + 1, w - 1)).
    const double a = value(p[row[1] + column[1]]), b = value(p[row[1] + column[2]]);
    const double d = value(p[row[2] + column[1]]), e = value(p[row[2] + column[2]]);
    out[c] = std::clamp(v, std::min({a, b, d, e}), std::max({a, b, d, e}));
  }
}

// Calls use(image, value) with the image in the type it holds and value(stored) its float: one test per
// lookup or scan, not per pixel.
template <typename Use>
void in_stored_type(const SourceImage& image, const Use& use) {
  if (image.holds_bytes()) {
    const auto& table = kByteValues;
    use(image.bytes, [&](std::uint8_t b) { return table[b]; });
  } else {
    use(image.floats, [](float v) { return v; });
  }
}

}  // namespace

void Source::sample(const Eigen::Vector2d& pixel, Interpolation how, float* values) const {
  std::array<double, 4> v{};
  if (image.channels > int(v.size())) throw Error("source " + name + ": more than 4 channels");
  in_stored_type(image, [&](const auto& im, const auto& value) {
    if (how == Interpolation::Bicubic) bicubic_of(im, pixel, value, v.data());
    else bilinear_of(im, pixel, value, v.data());
  });
  for (int c = 0; c < image.channels; ++c) values[c] = float(gain[c] * v[c] + offset[c]);
}

Interpolation parse_interpolation(const std::string& name) {
  if (name == "bilinear") return Interpolation::Bilinear;
  if (name == "bicubic") return Interpolation::Bicubic;
  throw Error("unknown interpolation '" + name + "' (expected bilinear or bicubic)");
}

SourceSet all_of(const std::vector<Source>& sources) {
  SourceSet out;
  for (const auto& s : sources) out.push_back(&s);
  return out;
}

std::vector<bool> reaches(const std::vector<const sensor::Sensor*>& sensors, const std::vector<Eigen::Vector3d>& points) {
  // One byte per sensor while the tasks write: neighbouring elements of a vector<bool> share a word, and two
  // tasks setting theirs at once lose one of the writes.
  std::vector<char> reached(sensors.size(), 0);
  tbb::parallel_for(std::size_t(0), sensors.size(), [&](std::size_t s) {
    const auto& sensor = *sensors[s];
    for (const auto& x : points) {
      const auto p = sensor.project(x);
      if (p && p->x() >= 0 && p->y() >= 0 && p->x() < sensor.width() && p->y() < sensor.height()) {
        reached[s] = 1;
        return;
      }
    }
  });
  return std::vector<bool>(reached.begin(), reached.end());
}

namespace {

// One source's sums per face and channel of its values where its item buffer shows the face, and the counts.
struct FaceSums {
  std::vector<double> sums;
  std::vector<std::uint32_t> counts;
};

// The values of every pixel that shows a face (gain·value + offset, as float) added to its sums, in pixel order,
// with the stored type's test, the gains and the indexing out of the loop (a Sceaux source is 6 Mpixels).
template <typename T, typename Value>
void add_face_values(const Image<T>& image, const Image<std::uint32_t>& ids, const double* gain,
                     const double* offset, const Value& value, FaceSums& out) {
  const int channels = image.channels;
  const T* pixel = image.pixels.data();
  const std::uint32_t* id = ids.pixels.data();
  for (std::size_t i = 0, n = ids.pixels.size(); i < n; ++i, pixel += channels) {
    if (id[i] == 0) continue;
    double* sum = &out.sums[std::size_t(id[i] - 1) * channels];
    for (int c = 0; c < channels; ++c) sum[c] += float(gain[c] * value(pixel[c]) + offset[c]);
    ++out.counts[id[i] - 1];
  }
}

FaceSums face_sums(const Source& source, std::size_t faces) {
  const int channels = source.image.channels;
  FaceSums out{std::vector<double>(faces * channels, 0.0), std::vector<std::uint32_t>(faces, 0)};
  const auto& ids = source.buffer.ids;
  if (ids.width != source.image.width || ids.height != source.image.height)
    throw Error("source " + source.name + ": its item buffer is " + std::to_string(ids.width) + " x " +
                std::to_string(ids.height) + ", its image " + std::to_string(source.image.width) + " x " +
                std::to_string(source.image.height));
  in_stored_type(source.image, [&](const auto& image, const auto& value) {
    add_face_values(image, ids, source.gain.data(), source.offset.data(), value, out);
  });
  return out;
}

}  // namespace

FaceDefaults face_defaults(const SourceSet& sources, std::size_t faces) {
  FaceDefaults out;
  out.channels = sources.empty() ? 1 : sources.front()->image.channels;
  for (const Source* s : sources)
    if (s->image.channels != out.channels)
      throw Error("source " + s->name + ": " + std::to_string(s->image.channels) + " channels, the others have " +
                  std::to_string(out.channels));
  std::vector<double> sums(faces * out.channels, 0.0);
  out.pixels.assign(faces, 0);
  // Each source's sums in parallel, added to the total in the sources' order (the same result for any number
  // of threads), with at most three sources' sums held at once.
  std::size_t next = 0;
  tbb::parallel_pipeline(
      3,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& control) -> std::size_t {
                                            if (next == sources.size()) control.stop();
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, FaceSums>(tbb::filter_mode::parallel,
                                                  [&](std::size_t i) { return face_sums(*sources[i], faces); }) &
          tbb::make_filter<FaceSums, void>(tbb::filter_mode::serial_in_order, [&](const FaceSums& one) {
            for (std::size_t k = 0; k < sums.size(); ++k) sums[k] += one.sums[k];
            for (std::size_t f = 0; f < faces; ++f) out.pixels[f] += one.counts[f];
          }));
  out.mean.assign(faces * out.channels, NAN);
  std::vector<double> total(out.channels, 0.0);
  std::size_t all = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    if (out.pixels[f] == 0) continue;
    all += out.pixels[f];
    for (int c = 0; c < out.channels; ++c) {
      out.mean[f * out.channels + c] = float(sums[f * out.channels + c] / out.pixels[f]);
      total[c] += sums[f * out.channels + c];
    }
  }
  out.global.assign(out.channels, 0.f);
  for (int c = 0; c < out.channels; ++c) out.global[c] = all ? float(total[c] / all) : 0.f;
  return out;
}

Normalisation parse_normalisation(const std::string& name) {
  if (name == "none") return Normalisation::None;
  if (name == "gain") return Normalisation::Gain;
  if (name == "affine") return Normalisation::Affine;
  throw Error("normalisation: expected none, gain or affine, got '" + name + "'");
}

namespace {

constexpr std::size_t kFewestSharedFaces = 10;  // a source sharing fewer is left as it is

struct LineFit {
  double gain = 1, offset = 0;
};

// ref ≈ gain·m + offset by weighted least squares: plain first, then three passes with Cauchy weights on the
// residuals (scale from the first fit's median absolute residual). Smooth in the data, unlike a hard trim, so
// that the alternation in normalise() can settle.
LineFit fit_line(const std::vector<double>& m, const std::vector<double>& ref, bool affine) {
  std::vector<double> w(m.size(), 1.0);
  LineFit fit;
  double sigma = 0;
  std::vector<double> residuals(m.size());
  for (int pass = 0; pass < 4; ++pass) {
    double sm = 0, sr = 0, smm = 0, smr = 0, n = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      sm += w[i] * m[i], sr += w[i] * ref[i], smm += w[i] * m[i] * m[i], smr += w[i] * m[i] * ref[i], n += w[i];
    }
    if (!(n > 0)) break;
    const double variance = smm / n - (sm / n) * (sm / n);
    if (affine && variance > 1e-12 * std::max(1e-12, smm / n)) {
      fit.gain = (smr / n - sm / n * sr / n) / variance;
      fit.offset = sr / n - fit.gain * sm / n;
    } else if (smm > 0) {
      fit.gain = smr / smm;
      fit.offset = 0;
    }
    if (pass == 3) break;  // the last pass's weights would not be used
    for (std::size_t i = 0; i < m.size(); ++i) residuals[i] = std::abs(ref[i] - fit.gain * m[i] - fit.offset);
    if (pass == 0) sigma = std::max(robust_sigma(residuals), 1e-12);
    for (std::size_t i = 0; i < m.size(); ++i) w[i] = cauchy_weight(residuals[i], sigma);
  }
  return fit;
}

// The faces the normalisation reads: every face of a small model, an even spread of at most about
// kNormalisationFaces of a large one (every k-th in the mesh's order). Two parameters per source and channel
// need far fewer than Sceaux's 175k faces: from a quarter of them the gains move by at most 0.4% and the
// offsets by 0.002, and the render by at most one grey level on 5% of its pixels, for a third of the time
// (docs/speed.md).
constexpr std::size_t kNormalisationFaces = 50000;
std::vector<std::uint32_t> normalisation_faces(std::size_t faces) {
  const std::size_t stride = (faces + kNormalisationFaces - 1) / kNormalisationFaces;
  std::vector<std::uint32_t> out;
  for (std::size_t f = 0; f < faces; f += std::max<std::size_t>(stride, 1)) out.push_back(std::uint32_t(f));
  return out;
}

// Each chosen face's centre as each source shows it (chosen faces x sources x channels, NaN where not shown),
// where the source's item buffer shows that face at the pixel and all around it: the same scene point in every
// image, so the values differ by the images' transforms alone.
std::vector<float> face_centre_values(const std::vector<Source*>& sources, const mesh::TriangleMesh& mesh,
                                      const std::vector<std::uint32_t>& chosen, int channels) {
  const std::size_t n = sources.size();
  std::vector<float> values(chosen.size() * n * channels, NAN);
  tbb::parallel_for(std::size_t(0), chosen.size(), [&](std::size_t k) {
    const std::uint32_t f = chosen[k];
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d centre = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    for (std::size_t i = 0; i < n; ++i) {
      const Source& s = *sources[i];
      const auto p = s.sensor->project(centre);
      if (!p) continue;
      const int px = int(std::floor(p->x())), py = int(std::floor(p->y()));
      if (px < 1 || py < 1 || px + 1 >= s.buffer.ids.width || py + 1 >= s.buffer.ids.height) continue;
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = s.buffer.ids.at(px + dx, py + dy) == f + 1;
      if (!all) continue;
      s.sample(*p, Interpolation::Bilinear, &values[(k * n + i) * channels]);  // gain 1 here
    }
  });
  return values;
}

// One channel's values at the faces two or more sources show (the only ones with a reference), packed: per
// face its sources' values in source order, and per source its faces in face order. The rounds then read only
// these, in the order the full arrays would be read, so the sums and medians are the same to the bit.
struct SharedFaces {
  struct Entry {
    std::uint32_t index;  // the source (in by_face) or the shared face (in by_source)
    float value;
  };
  std::vector<std::size_t> start;            // by_face[start[k]..start[k+1]) are shared face k's values
  std::vector<Entry> by_face;
  std::vector<std::vector<Entry>> by_source;  // per source: (shared face, value)
};

SharedFaces shared_faces(const std::vector<float>& values, std::size_t faces, std::size_t n, int channels, int c) {
  SharedFaces out;
  out.by_source.resize(n);
  out.start.push_back(0);
  for (std::size_t f = 0; f < faces; ++f) {
    std::size_t seen = 0;
    for (std::size_t j = 0; j < n; ++j) seen += std::isfinite(values[(f * n + j) * channels + c]);
    if (seen < 2) continue;
    const auto k = std::uint32_t(out.start.size() - 1);
    for (std::size_t j = 0; j < n; ++j) {
      const float v = values[(f * n + j) * channels + c];
      if (!std::isfinite(v)) continue;
      out.by_face.push_back({std::uint32_t(j), v});
      out.by_source[j].push_back({k, v});
    }
    out.start.push_back(out.by_face.size());
  }
  return out;
}

// One round for one channel: each shared face's reference (the median of its sources' transformed values),
// then each source's transform fitted to the references. Faces, then sources, are independent: in parallel.
void normalisation_round(const SharedFaces& shared, const std::vector<Source*>& sources, int c, bool affine,
                         std::vector<std::size_t>& used) {
  const std::size_t count = shared.start.size() - 1;
  std::vector<double> ref(count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<double> all;
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      all.clear();
      for (std::size_t e = shared.start[k]; e < shared.start[k + 1]; ++e) {
        const auto& [j, v] = shared.by_face[e];
        all.push_back(sources[j]->gain[c] * v + sources[j]->offset[c]);
      }
      const auto middle = all.begin() + std::ptrdiff_t(all.size() / 2);  // median(), without its copy
      std::nth_element(all.begin(), middle, all.end());
      ref[k] = *middle;
    }
  });
  tbb::parallel_for(std::size_t(0), sources.size(), [&](std::size_t i) {
    const auto& mine = shared.by_source[i];
    used[i] = mine.size();
    if (mine.size() < kFewestSharedFaces) return;  // too few shared faces: left as it is, and the report says so
    std::vector<double> m, r;
    m.reserve(mine.size()), r.reserve(mine.size());
    for (const auto& [k, v] : mine) m.push_back(v), r.push_back(ref[k]);
    const LineFit fit = fit_line(m, r, affine);
    sources[i]->gain[c] = fit.gain;
    sources[i]->offset[c] = fit.offset;
  });
}

// After each round the mean of the fitted sources' transforms is made the identity: the scale of the whole set
// is free, and fixing it by the mean is continuous in the data. (Making the source of median gain the identity
// was not: a small change in the values could hand that role to another source and move every render's
// colours by a step.)
void fix_gauge(const std::vector<Source*>& sources, const std::vector<std::size_t>& used, int c) {
  double gain = 0, offset = 0;
  int fitted = 0;
  for (std::size_t i = 0; i < sources.size(); ++i)
    if (used[i] >= kFewestSharedFaces) gain += sources[i]->gain[c], offset += sources[i]->offset[c], ++fitted;
  if (fitted == 0 || !(gain > 0)) return;
  gain /= fitted, offset /= fitted;
  const double alpha = 1 / gain, beta = -offset / gain;
  for (Source* src : sources) {
    src->gain[c] *= alpha;
    src->offset[c] = alpha * src->offset[c] + beta;
  }
}

}  // namespace

nlohmann::json normalise(const std::vector<Source*>& sources, const mesh::TriangleMesh& mesh, Normalisation mode) {
  nlohmann::json out = nlohmann::json::array();
  if (sources.empty()) return out;
  const int channels = sources.front()->image.channels;
  for (Source* s : sources) {
    s->gain.assign(channels, 1.0);
    s->offset.assign(channels, 0.0);
  }
  if (mode == Normalisation::None) {
    for (const Source* s : sources)
      out.push_back({{"name", s->name}, {"gain", s->gain}, {"offset", s->offset}, {"faces", 0}});
    return out;
  }
  const std::vector<std::uint32_t> chosen = normalisation_faces(mesh.num_faces());
  const std::size_t faces = chosen.size(), n = sources.size();
  const std::vector<float> values = face_centre_values(sources, mesh, chosen, channels);
  // The values' scale per channel (median magnitude), for a convergence test that radiances and photos share.
  std::vector<double> scale(channels, 1.0);
  std::vector<SharedFaces> shared;
  for (int c = 0; c < channels; ++c) {
    std::vector<double> v;
    for (std::size_t k = c; k < values.size(); k += channels)
      if (std::isfinite(values[k])) v.push_back(std::abs(values[k]));
    if (!v.empty()) scale[c] = std::max(median(v), 1e-12);
    shared.push_back(shared_faces(values, faces, n, channels, c));
  }
  // The reference at each face is the median of the sources' transformed values there, and each source's
  // transform is fitted to the references: alternated (of an even count the upper middle value) until
  // the transforms stop changing, at most 50 rounds.
  std::vector<std::size_t> used(n, 0);
  int rounds = 0;
  bool converged = false;
  while (!converged && rounds < 50) {
    ++rounds;
    double change = 0;
    for (int c = 0; c < channels; ++c) {
      std::vector<double> before_gain, before_offset;
      for (const Source* src : sources) before_gain.push_back(src->gain[c]), before_offset.push_back(src->offset[c]);
      normalisation_round(shared[c], sources, c, mode == Normalisation::Affine, used);
      fix_gauge(sources, used, c);
      for (std::size_t i = 0; i < n; ++i)
        change = std::max({change, std::abs(sources[i]->gain[c] - before_gain[i]),
                           std::abs(sources[i]->offset[c] - before_offset[i]) / scale[c]});
    }
    converged = change < 1e-4;  // gains, and offsets relative to the values' scale: far below a grey level
  }
  for (std::size_t i = 0; i < n; ++i)
    out.push_back({{"name", sources[i]->name}, {"gain", sources[i]->gain}, {"offset", sources[i]->offset},
                   {"faces", used[i]}, {"rounds", rounds}, {"converged", converged}});
  return out;
}

namespace {

// One view's source: its image, and its item buffer from umbra-itembuf's folder (checked), the cache, or cast.
Source load_source(const raycast::Scene& scene, const io::View& view, std::unique_ptr<sensor::Sensor> sensor,
                   const std::string& path, const SourceBufferOptions& buffers) {
  Source s;
  s.name = view.name;
  s.sensor = std::move(sensor);
  s.image = read_source_image(path);
  if (s.image.width != s.sensor->width() || s.image.height != s.sensor->height())
    throw Error(path + ": " + std::to_string(s.image.width) + "x" + std::to_string(s.image.height) +
                " pixels, but view " + s.name + "'s camera has " + std::to_string(s.sensor->width()) + "x" +
                std::to_string(s.sensor->height()));
  raycast::ItemBufferOptions options;
  options.supersampling = buffers.supersampling;
  options.adaptive = buffers.adaptive && buffers.supersampling > 1;
  const io::ViewFiles written(buffers.itembuf_dir, view.name);
  if (!buffers.itembuf_dir.empty() && std::filesystem::exists(written.ids())) {
    s.buffer.ids = io::read_image_u32(written.ids());
    s.buffer.depth = io::read_image_float(written.depth());
    raycast::check_item_buffer(scene, *s.sensor, s.buffer, raycast::DepthKind::Range, written.ids());
    s.buffer_origin = "read";
  } else if (!buffers.cache_dir.empty()) {
    auto cached = raycast::cached_item_buffer(scene, *s.sensor, options, buffers.cache_dir);
    if (!cached.note.empty()) log("view " + view.name + ": " + cached.note);
    s.buffer = std::move(cached.buffer);
    s.buffer_origin = cached.from_cache ? "cache" : cached.stored ? "cast and cached" : "cast";
  } else {
    s.buffer = raycast::render_item_buffer(scene, *s.sensor, options);
  }
  s.gain.assign(s.image.channels, 1.0);
  s.offset.assign(s.image.channels, 0.0);
  return s;
}

}  // namespace

std::vector<Source> load_sources(const raycast::Scene& scene, const std::vector<io::View>& views,
                                 const std::optional<geo::Frame>& frame,
                                 const std::function<std::string(const io::View&)>& image_of,
                                 const std::vector<Eigen::Vector3d>& points, const SourceBufferOptions& buffers,
                                 std::vector<std::string>& left_out) {
  std::vector<std::unique_ptr<sensor::Sensor>> sensors;
  std::vector<const sensor::Sensor*> raw;
  for (const auto& v : views) {
    sensors.push_back(sensor::make_sensor(v, frame));
    raw.push_back(sensors.back().get());
  }
  const auto reach = reaches(raw, points);
  std::vector<std::size_t> wanted;
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (reach[i]) wanted.push_back(i);
    else left_out.push_back(views[i].name);
  }
  // The photos are decoded and their buffers read or cast in parallel (decoding a JPEG is one thread's work);
  // an error is reported for the first view in the file's order that has one, whichever thread met it first.
  std::vector<Source> out(wanted.size());
  std::vector<std::exception_ptr> errors(wanted.size());
  tbb::parallel_for(std::size_t(0), wanted.size(), [&](std::size_t j) {
    try {
      const std::size_t i = wanted[j];
      out[j] = load_source(scene, views[i], std::move(sensors[i]), image_of(views[i]), buffers);
    } catch (...) {
      errors[j] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

std::vector<Source*> sources_for(std::vector<Source>& sources, const std::vector<Eigen::Vector3d>& points,
                                 const std::string& leave_out, std::vector<std::string>& left_out) {
  std::vector<Source*> candidates;
  std::vector<const sensor::Sensor*> sensors;
  for (auto& s : sources)
    if (s.name != leave_out) candidates.push_back(&s), sensors.push_back(s.sensor.get());
  const auto reach = reaches(sensors, points);
  std::vector<Source*> out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (reach[i]) out.push_back(candidates[i]);
    else left_out.push_back(candidates[i]->name);
  }
  return out;
}

Source textured_source(const raycast::Scene& scene, std::unique_ptr<sensor::Sensor> sensor, const std::string& name,
                       const std::function<double(const Eigen::Vector3d&)>& texture) {
  Source s;
  s.name = name;
  Image<float> image(sensor->width(), sensor->height(), 1, 0.f);
  tbb::parallel_for(0, image.height, [&](int y) {
    for (int x = 0; x < image.width; ++x) {
      const auto ray = sensor->ray({x + 0.5, y + 0.5});
      if (!ray) continue;
      if (const auto hit = scene.intersect(ray->origin, ray->direction))
        image.at(x, y) = float(texture(ray->origin + hit->distance * ray->direction));
    }
  });
  s.image = std::move(image);
  s.buffer = raycast::render_item_buffer(scene, *sensor);
  s.gain = {1.0};
  s.offset = {0.0};
  s.sensor = std::move(sensor);
  return s;
}

}  // namespace umbra::synth
