// The light fit (light.hpp): sunlit/shady pairs from an image's buffers, and a, b, u, v from them.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/error.hpp"
#include "core/mask.hpp"
#include "core/robust.hpp"
#include "core/statistics.hpp"
#include "light/light.hpp"

namespace umbra::light {

namespace {

enum State : std::uint8_t { kOther = 0, kSunHorizontal = 1, kShadeHorizontal = 2 };

// The pixels of one side of one pair: the image's values and the terms' at them.
struct Side {
  std::vector<std::vector<double>> value, from_sky, from_sun;
  std::vector<std::vector<std::vector<double>>> sky_orders, sun_orders;  // [order][channel][pixel]
  std::vector<double> visibility, cos;
  void add(const Image<float>& image, const shadow::ShadowBuffer& shadow, const PixelTerms* terms, int x, int y) {
    const int channels = image.channels;
    if (value.empty()) value.resize(std::size_t(channels)), from_sky.resize(std::size_t(channels)), from_sun.resize(std::size_t(channels));
    for (int c = 0; c < channels; ++c) value[std::size_t(c)].push_back(image.at(x, y, c));
    cos.push_back(shadow.delta_cos.at(x, y));
    if (!terms) return;
    visibility.push_back(terms->visibility_at(x, y));
    if (terms->from_sky.pixels.empty()) return;
    for (int c = 0; c < channels; ++c) {
      from_sky[std::size_t(c)].push_back(terms->from_sky.at(x, y, c));
      from_sun[std::size_t(c)].push_back(terms->from_sun.at(x, y, c));
    }
    if (terms->sky_orders.empty()) return;
    sky_orders.resize(terms->sky_orders.size(), std::vector<std::vector<double>>(std::size_t(channels)));
    sun_orders.resize(terms->sun_orders.size(), std::vector<std::vector<double>>(std::size_t(channels)));
    for (std::size_t k = 0; k < sky_orders.size(); ++k)
      for (int c = 0; c < channels; ++c) {
        sky_orders[k][std::size_t(c)].push_back(terms->sky_orders[k].at(x, y, c));
        sun_orders[k][std::size_t(c)].push_back(terms->sun_orders[k].at(x, y, c));
      }
  }
  std::size_t size() const { return value.empty() ? 0 : value[0].size(); }
};

std::vector<double> medians(const std::vector<std::vector<double>>& v) {
  std::vector<double> out;
  for (const auto& x : v)
    if (!x.empty()) out.push_back(median(x));
  return out;
}

// States per pixel: sunlit or cast-shadow near-horizontal model, unsaturated.
Image<std::uint8_t> horizontal_states(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                      const shadow::ShadowBuffer& shadow, const Eigen::Vector3d& up, const FitOptions& options) {
  const int w = image.width, h = image.height;
  const double horizontal = std::cos(options.horizontal_deg * M_PI / 180);
  Image<std::uint8_t> state(w, h, 1, kOther);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto id = shadow.ids.at(x, y);
      if (id == 0 || std::abs(mesh.face_normal(id - 1).dot(up)) < horizontal) continue;
      bool saturated = false;
      for (int c = 0; c < image.channels; ++c) saturated |= !(image.at(x, y, c) < options.saturation);
      if (saturated) continue;
      const auto m = shadow.mask.at(x, y);
      if (shadow::sees_sun(m)) state.at(x, y) = kSunHorizontal;
      if (m == shadow::kCast) state.at(x, y) = kShadeHorizontal;
    }
  return state;
}

// The pixels of one pair.
struct PairPixels {
  Side sun, shade;
  long sx = 0, sy = 0;
};
using PairKey = std::tuple<std::uint32_t, int, int>;  // face, and the image block within it (options.block > 0)

// Pairing::Edge: each clean shady pixel against the clean sunlit pixel nearest across the shadow's edge on the
// same object (within `band` pixels along a row, column or diagonal). Matched one to one, the two sides hold the
// same mixture of textures where a region's median would compare paving in shade with asphalt in sun.
template <class Key>
void pair_across_edges(const Image<float>& image, const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadow,
                       const PixelTerms* terms, const Image<std::uint8_t>& state, const Image<std::uint8_t>& clean,
                       int band, const Key& key, std::map<PairKey, PairPixels>& faces) {
  const int w = image.width, h = image.height;
  const auto& ids = shadow.ids;
  auto object_of = [&](int x, int y) { return mesh.object_ids.empty() ? 0u : mesh.object_ids[ids.at(x, y) - 1]; };
  static constexpr int kDirections[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!clean.at(x, y) || state.at(x, y) != kShadeHorizontal) continue;
      const auto object = object_of(x, y);
      int best = band + 1, bx = -1, by = -1;
      for (const auto& d : kDirections) {
        const int steps = std::min(best - 1, d[0] && d[1] ? band * 10 / 14 : band);
        for (int k = 1; k <= steps; ++k) {
          const int xx = x + k * d[0], yy = y + k * d[1];
          if (xx < 0 || yy < 0 || xx >= w || yy >= h || ids.at(xx, yy) == 0 || object_of(xx, yy) != object) break;
          if (state.at(xx, yy) == kSunHorizontal && clean.at(xx, yy)) {
            const int distance = d[0] && d[1] ? k * 14 / 10 : k;
            if (distance < best) best = distance, bx = xx, by = yy;
            break;
          }
          if (state.at(xx, yy) == kOther) break;  // a wall, a steep face: not the same surface any more
        }
      }
      if (bx < 0) continue;
      auto& f = faces[key(x, y)];
      f.shade.add(image, shadow, terms, x, y);
      f.sun.add(image, shadow, terms, bx, by);
      f.sx += x;
      f.sy += y;
    }
}

// Pairing::Region (the paper's): all of a face's clean shady pixels against its clean sunlit pixels within `band`
// pixels of the shade: the same surface close by, so the same albedo as far as the model knows.
template <class Key>
void pair_regions(const Image<float>& image, const shadow::ShadowBuffer& shadow, const PixelTerms* terms,
                  const Image<std::uint8_t>& state, const Image<std::uint8_t>& clean, int band, const Key& key,
                  std::map<PairKey, PairPixels>& faces) {
  const int w = image.width, h = image.height;
  Image<std::uint8_t> shade(w, h, 1, 0);
  for (std::size_t i = 0; i < shade.pixels.size(); ++i) shade.pixels[i] = state.pixels[i] == kShadeHorizontal;
  const Image<std::uint8_t> near = dilate_square(shade, band);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!clean.at(x, y)) continue;
      const auto s = state.at(x, y);
      if (s == kSunHorizontal && !near.at(x, y)) continue;
      auto& f = faces[key(x, y)];
      (s == kSunHorizontal ? f.sun : f.shade).add(image, shadow, terms, x, y);
      if (s == kShadeHorizontal) {
        f.sx += x;
        f.sy += y;
      }
    }
}

}  // namespace

nlohmann::json EdgeWidth::to_json() const {
  nlohmann::json p = nlohmann::json::array();
  for (const double v : profile) p.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
  return {{"gap_px", gap}, {"measured", measured}, {"lines", lines}, {"profile", p}};
}

EdgeWidth measure_edge_width(const Image<float>& image, const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadow,
                             const Eigen::Vector3d& up, const FitOptions& options, int reach, double tolerance,
                             std::size_t least_lines, int fallback) {
  const int w = image.width, h = image.height;
  const Image<std::uint8_t> state = horizontal_states(image, mesh, shadow, up, options);
  auto object_of = [&](int x, int y) { return mesh.object_ids.empty() ? 0u : mesh.object_ids[shadow.ids.at(x, y) - 1]; };
  auto luminance = [&](int x, int y) {
    double v = 0;
    for (int c = 0; c < image.channels; ++c) v += image.at(x, y, c);
    return v / image.channels;
  };
  // offsets[i]: -reach..-1 then 1..reach; one log value per line.
  std::vector<std::vector<double>> offsets(std::size_t(2 * reach));
  EdgeWidth out;
  out.gap = fallback;
  static constexpr int kAxes[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  std::vector<double> line(std::size_t(2 * reach)), far;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (state.at(x, y) != kShadeHorizontal) continue;
      for (const auto& d : kAxes) {
        const int sx = x + d[0], sy = y + d[1];
        if (sx < 0 || sy < 0 || sx >= w || sy >= h || state.at(sx, sy) != kSunHorizontal) continue;
        const auto object = object_of(x, y);
        bool whole = true;
        for (int j = 0; j < reach && whole; ++j)
          for (const int side : {-1, 1}) {
            // side -1: the shade, from (x, y) away from the edge; side 1: the sun, from (sx, sy) on.
            const int px = side < 0 ? x - j * d[0] : sx + j * d[0], py = side < 0 ? y - j * d[1] : sy + j * d[1];
            if (px < 0 || py < 0 || px >= w || py >= h || state.at(px, py) != (side < 0 ? kShadeHorizontal : kSunHorizontal) ||
                object_of(px, py) != object || !(luminance(px, py) > 0)) {
              whole = false;
              break;
            }
            line[std::size_t(side < 0 ? reach - 1 - j : reach + j)] = std::log(luminance(px, py));
          }
        if (!whole) continue;
        far.assign(line.begin() + reach + reach / 2, line.end());
        const double reference = median(far);
        for (std::size_t i = 0; i < line.size(); ++i) offsets[i].push_back(line[i] - reference);
        ++out.lines;
      }
    }
  if (out.lines < least_lines) return out;
  for (const auto& o : offsets) out.profile.push_back(median(o));
  const std::vector<double> shade_far(out.profile.begin(), out.profile.begin() + reach / 2);
  const std::vector<double> sun_far(out.profile.end() - reach / 2, out.profile.end());
  const double shade_level = median(shade_far), sun_level = median(sun_far);
  const double contrast = sun_level - shade_level;
  if (!(contrast > 0)) return out;
  // Each side's first offset from which the profile moves by at most `tolerance` of the contrast per pixel over
  // the next two pixels: where the transition ends. Further on, the shade's own gradient (the sky hidden by the
  // wall that casts it) and the texture's change are the light model's and the pairs' business, not the edge's.
  auto settled = [&](int side) {
    auto at = [&](int k) { return out.profile[std::size_t(side < 0 ? reach - k : reach + k - 1)]; };
    for (int k = 1; k + 2 <= reach; ++k)
      if (std::abs(at(k + 1) - at(k)) <= tolerance * contrast && std::abs(at(k + 2) - at(k + 1)) <= tolerance * contrast)
        return k;
    return reach / 2;
  };
  out.gap = std::clamp(std::max(settled(-1), settled(1)), 1, reach / 2);
  out.measured = true;
  return out;
}

std::vector<SamplePair> sample_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                     const shadow::ShadowBuffer& shadow, const Eigen::Vector3d& up,
                                     const FitOptions& options, const PixelTerms* terms) {
  if (options.boundary_gap < 0) {
    FitOptions measured = options;
    measured.boundary_gap = measure_edge_width(image, mesh, shadow, up, options).gap;
    return sample_pairs(image, mesh, shadow, up, measured, terms);
  }
  const int w = image.width, h = image.height;
  const auto& ids = shadow.ids;
  if (ids.width != w || ids.height != h || shadow.mask.width != w || shadow.mask.height != h)
    throw Error("light fit: image, item buffer and shadow buffer differ in size");
  if (terms && !terms->visibility.pixels.empty() && (terms->visibility.width != w || terms->visibility.height != h))
    throw Error("light fit: image and sky terms differ in size");
  const int g = options.boundary_gap;
  const int band = options.band > 0 ? options.band : options.pairing == Pairing::Edge ? 2 * g + 3 : 20;
  if (options.pairing == Pairing::Edge && band < 2 * g + 1)
    throw Error("light fit: a band of " + std::to_string(band) + " px cannot reach across a gap of " + std::to_string(g) +
                " px either side of a shadow edge: clean pixels of the two kinds are at least " + std::to_string(2 * g + 1) +
                " px apart");
  if (options.block > 0 && options.block * options.block < options.min_pixels)
    throw Error("light fit: an image block of " + std::to_string(options.block) + " px holds at most " +
                std::to_string(options.block * options.block) + " pixels, fewer than the " + std::to_string(options.min_pixels) +
                " a pair needs (--min-pixels)");
  const Image<std::uint8_t> state = horizontal_states(image, mesh, shadow, up, options);
  // Clean pixels: the whole neighbourhood in the same state, away from shadow edges (penumbra, registration).
  Image<std::uint8_t> clean(w, h, 1, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto s = state.at(x, y);
      if (s == kOther) continue;
      bool same = true;
      for (int dy = -g; dy <= g && same; ++dy)
        for (int dx = -g; dx <= g && same; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          same = state.at(xx, yy) == s && ids.at(xx, yy) == ids.at(x, y);
        }
      clean.at(x, y) = same;
    }
  std::map<std::tuple<std::uint32_t, int, int>, PairPixels> faces;
  auto key = [&](int x, int y) {
    return std::tuple{ids.at(x, y), options.block > 0 ? x / options.block : 0, options.block > 0 ? y / options.block : 0};
  };
  if (options.pairing == Pairing::Edge)
    pair_across_edges(image, mesh, shadow, terms, state, clean, band, key, faces);
  else
    pair_regions(image, shadow, terms, state, clean, band, key, faces);
  std::vector<SamplePair> pairs;
  for (const auto& [id, f] : faces) {
    if (int(f.sun.size()) < options.min_pixels || int(f.shade.size()) < options.min_pixels) continue;
    SamplePair p;
    p.x = int(f.sx / long(f.shade.size()));
    p.y = int(f.sy / long(f.shade.size()));
    p.sun = medians(f.sun.value);
    p.shade = medians(f.shade.value);
    p.sun_cos = median(f.sun.cos);
    if (!f.sun.visibility.empty()) {
      p.sun_visibility = median(f.sun.visibility);
      p.shade_visibility = median(f.shade.visibility);
    }
    p.sun_from_sky = medians(f.sun.from_sky);
    p.sun_from_sun = medians(f.sun.from_sun);
    p.shade_from_sky = medians(f.shade.from_sky);
    p.shade_from_sun = medians(f.shade.from_sun);
    for (const auto& o : f.sun.sky_orders) p.sun_sky_orders.push_back(medians(o));
    for (const auto& o : f.sun.sun_orders) p.sun_sun_orders.push_back(medians(o));
    for (const auto& o : f.shade.sky_orders) p.shade_sky_orders.push_back(medians(o));
    for (const auto& o : f.shade.sun_orders) p.shade_sun_orders.push_back(medians(o));
    pairs.push_back(p);
  }
  return pairs;
}

double pair_ambient(const SamplePair& p, std::size_t c, double cos_theta1, const PairBounce& bounce) {
  const double r = p.shade[c] / p.sun[c];
  const double cos_l = std::isfinite(p.sun_cos) ? p.sun_cos : cos_theta1;
  const double numerator = r * (cos_l + bounce.sun_from_sun) - bounce.shade_from_sun;
  const double denominator = cos_theta1 * (p.shade_visibility + bounce.shade_from_sky - r * (p.sun_visibility + bounce.sun_from_sky)) +
                             numerator;
  return numerator / denominator;
}

PairBounce PairBounce::of(const SamplePair& p, std::size_t c) {
  if (p.sun_from_sky.empty()) return {};
  return {p.sun_from_sky[c], p.sun_from_sun[c], p.shade_from_sky[c], p.shade_from_sun[c]};
}

namespace {

double pair_a(const SamplePair& p, std::size_t c, double cos_theta1) {
  return pair_ambient(p, c, cos_theta1, PairBounce::of(p, c));
}

// The points of the shady line shade - A·Bs = u + v·(Vs·A), A the sunlit side's albedo under (a, b): x = Vs·A,
// y = shade - A·Bs per pair.
void shade_line_points(const std::vector<SamplePair>& pairs, std::size_t c, const ChannelLight& l, double cos_theta1,
                       std::vector<double>& xs, std::vector<double>& ys) {
  for (const auto& p : pairs) {
    const bool bounce = !p.sun_from_sky.empty();
    const double cos_l = std::isfinite(p.sun_cos) ? p.sun_cos : cos_theta1;
    const double lit = l.a * p.sun_visibility + l.b * cos_l + (bounce ? l.a * p.sun_from_sky[c] + l.b * p.sun_from_sun[c] : 0);
    const double albedo = p.sun[c] / lit;
    const double shade_bounce = bounce ? l.a * p.shade_from_sky[c] + l.b * p.shade_from_sun[c] : 0;
    xs.push_back(p.shade_visibility * albedo);
    ys.push_back(p.shade[c] - albedo * shade_bounce);
  }
}

// The robust line through those points: Cauchy-weighted least squares, bounded, converged on the parameters.
// False when it does not converge.
bool shade_line(const std::vector<SamplePair>& pairs, std::size_t c, ChannelLight& l, double cos_theta1) {
  std::vector<double> xs, ys;
  shade_line_points(pairs, c, l, cos_theta1, xs, ys);
  const double scale = median(xs);
  double u = 0, v = l.a, sigma = 0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    std::vector<double> residuals;
    for (std::size_t i = 0; i < xs.size(); ++i) residuals.push_back(std::abs(ys[i] - (u + v * xs[i])));
    sigma = std::max(robust_sigma(residuals), 1e-12 * scale);
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double weight = iteration == 0 ? 1.0 : cauchy_weight(ys[i] - (u + v * xs[i]), sigma);
      const Eigen::Vector2d row(1, xs[i]);
      normal += weight * row * row.transpose();
      rhs += weight * row * ys[i];
    }
    const Eigen::Vector2d next = normal.ldlt().solve(rhs);
    const double change = std::abs(next.x() - u) + std::abs(next.y() - v) * scale;
    u = next.x();
    v = next.y();
    if (iteration > 0 && change < 1e-9 * scale) {
      l.u = u;
      l.v = v;
      l.v_standard_error = std::sqrt((sigma * sigma * normal.inverse())(1, 1));
      double s = 0;
      std::size_t n = 0;
      l.outliers = 0;
      for (std::size_t i = 0; i < xs.size(); ++i) {
        const double r = ys[i] - (u + v * xs[i]);
        if (std::abs(r) > 3 * sigma) {
          ++l.outliers;
          continue;
        }
        s += r * r;
        ++n;
      }
      l.residual_rms = n ? std::sqrt(s / double(n)) : 0;
      return true;
    }
  }
  return false;
}

}  // namespace

LightModel fit_light(const std::vector<SamplePair>& pairs, double cos_theta1, const FitOptions& options) {
  if (!(cos_theta1 >= 0.02))
    throw Error("light fit: grazing sun (cos of the incidence on horizontal ground " + std::to_string(cos_theta1) +
                "): b = (1 - a) / cos is undefined; fit at a higher sun or give a and b");
  if (pairs.empty())
    throw Error("light fit: no horizontal surface has both sunlit and shady pixels away from shadow edges");
  LightModel model;
  model.cos_theta1 = cos_theta1;
  const std::size_t channels = pairs.front().sun.size();
  for (std::size_t c = 0; c < channels; ++c) {
    ChannelLight l;
    l.pairs = pairs.size();
    std::vector<double> as, suns;
    for (const auto& p : pairs) {
      if (!(p.sun[c] > 0)) throw Error("light fit: a sunlit sample is not positive (channel " + std::to_string(c) + ")");
      const double a = pair_a(p, c, cos_theta1);
      if (std::isfinite(a)) as.push_back(a);
      suns.push_back(p.sun[c]);
    }
    if (as.empty()) throw Error("light fit: no pair gives a finite ambient term (channel " + std::to_string(c) + ")");
    // The densest half of the pairs: pairs whose two sides hold different textures (a shadow edge along the edge
    // of a pavement) scatter a, most of them one way.
    l.a = shortest_half_median(as);
    if (!(l.a < 1))
      throw Error("light fit: shady samples are as bright as sunlit ones (a = " + std::to_string(l.a) +
                  "): no shadow to fit, or the model's shadows fall where the image has none");
    l.a = std::max(l.a, 0.0);
    l.b = (1 - l.a) / cos_theta1;
    const double spread = (quantile(suns, 0.9) - quantile(suns, 0.1)) / median(suns);
    auto one_albedo = [&] {
      l.single_albedo = true;
      l.u = 0;
      l.v = l.a;
      l.outliers = 0;
      l.v_standard_error = 0;
      std::vector<double> xs, ys;
      shade_line_points(pairs, c, l, cos_theta1, xs, ys);
      double s = 0;
      for (std::size_t i = 0; i < xs.size(); ++i) s += std::pow(ys[i] - l.v * xs[i], 2);
      l.residual_rms = std::sqrt(s / double(xs.size()));
    };
    const std::string channel = "channel " + std::to_string(c) + ": ";
    if (pairs.size() < 3 || spread < options.min_albedo_spread) {
      one_albedo();
    } else if (!shade_line(pairs, c, l, cos_theta1)) {
      model.notes.push_back(channel + "the shady line did not converge in 50 iterations: u = 0, v = a");
      one_albedo();
    } else if (!(l.v > 0)) {
      model.notes.push_back(channel + "the shady intensity does not grow with albedo (v = " + std::to_string(l.v) +
                            "): u = 0, v = a");
      one_albedo();
    } else if (!(l.v_standard_error < options.max_v_relative_error * l.v)) {
      one_albedo();
    }
    model.channels.push_back(l);
  }
  return model;
}

}  // namespace umbra::light
