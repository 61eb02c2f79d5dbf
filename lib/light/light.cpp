#include "core/robust.hpp"
#include "core/statistics.hpp"
#include "light/light.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include "core/error.hpp"
#include "core/json_reader.hpp"

namespace umbra::light {

namespace {

enum State : std::uint8_t { kOther = 0, kSunHorizontal = 1, kShadeHorizontal = 2 };

// Square dilation of a 0/1 mask by `radius` pixels (separable running maximum).
Image<std::uint8_t> dilate(const Image<std::uint8_t>& mask, int radius) {
  const int w = mask.width, h = mask.height;
  Image<std::uint8_t> rows(w, h, 1, 0), out(w, h, 1, 0);
  for (int y = 0; y < h; ++y) {
    int last = -1000000;  // column of the latest set pixel seen from the left
    std::vector<int> next(std::size_t(w), 1000000);
    for (int x = w - 1, seen = 1000000; x >= 0; --x) {
      if (mask.at(x, y)) seen = x;
      next[std::size_t(x)] = seen;
    }
    for (int x = 0; x < w; ++x) {
      if (mask.at(x, y)) last = x;
      rows.at(x, y) = (x - last <= radius || next[std::size_t(x)] - x <= radius) ? 1 : 0;
    }
  }
  for (int x = 0; x < w; ++x) {
    int last = -1000000;
    std::vector<int> next(std::size_t(h), 1000000);
    for (int y = h - 1, seen = 1000000; y >= 0; --y) {
      if (rows.at(x, y)) seen = y;
      next[std::size_t(y)] = seen;
    }
    for (int y = 0; y < h; ++y) {
      if (rows.at(x, y)) last = y;
      out.at(x, y) = (y - last <= radius || next[std::size_t(y)] - y <= radius) ? 1 : 0;
    }
  }
  return out;
}

}  // namespace

nlohmann::json LightModel::to_json() const {
  nlohmann::json channels_json = nlohmann::json::array();
  for (const auto& c : channels)
    channels_json.push_back({{"a", c.a}, {"b", c.b}, {"u", c.u}, {"v", c.v}, {"pairs", c.pairs},
                             {"outliers", c.outliers}, {"residual_rms", c.residual_rms},
                             {"v_standard_error", c.v_standard_error}, {"single_albedo", c.single_albedo}});
  return {{"cos_theta1", cos_theta1}, {"channels", channels_json}};
}

LightModel LightModel::from_json(const nlohmann::json& j, const std::string& where) {
  LightModel m;
  auto number = [&](const nlohmann::json& o, const char* name) {
    if (!o.is_object() || !o.contains(name) || !o[name].is_number() || !std::isfinite(o[name].get<double>()))
      throw Error(located(where, "", std::string(name) + ": expected a finite number"));
    return o[name].get<double>();
  };
  m.cos_theta1 = number(j, "cos_theta1");
  if (!(m.cos_theta1 > 0 && m.cos_theta1 <= 1))
    throw Error(located(where, "", "cos_theta1: expected the cosine of a sun above the ground, in (0, 1]"));
  if (!j.contains("channels") || !j["channels"].is_array() || j["channels"].empty())
    throw Error(located(where, "", "channels: expected a non-empty array"));
  for (const auto& c : j["channels"]) {
    ChannelLight l;
    l.a = number(c, "a");
    l.b = number(c, "b");
    l.u = number(c, "u");
    l.v = number(c, "v");
    if (!(l.v > 0)) throw Error(located(where, "", "v: the shady model's slope must be positive"));
    if (!(l.a >= 0 && l.b >= 0 && l.a + l.b > 0))
      throw Error(located(where, "", "a, b: expected a >= 0, b >= 0 and a + b > 0 (the sunlit light a + b cos(theta))"));
    m.channels.push_back(l);
  }
  return m;
}

LightModel LightModel::read(const std::string& path) {
  return from_json(read_json_file(path), path);  // the whole file: valid JSON followed by anything is refused
}

std::vector<SamplePair> sample_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                     const shadow::ShadowBuffer& shadow, const Eigen::Vector3d& up,
                                     const FitOptions& options) {
  const int w = image.width, h = image.height, channels = image.channels;
  const auto& ids = shadow.ids;
  if (ids.width != w || ids.height != h || shadow.mask.width != w || shadow.mask.height != h)
    throw Error("light fit: image, item buffer and shadow buffer differ in size");
  const double horizontal = std::cos(options.horizontal_deg * M_PI / 180);
  Image<std::uint8_t> state(w, h, 1, kOther);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto id = ids.at(x, y);
      if (id == 0 || std::abs(mesh.face_normal(id - 1).dot(up)) < horizontal) continue;
      bool saturated = false;
      for (int c = 0; c < channels; ++c) saturated |= !(image.at(x, y, c) < options.saturation);
      if (saturated) continue;
      const auto m = shadow.mask.at(x, y);
      if (m == shadow::kLit) state.at(x, y) = kSunHorizontal;
      if (m == shadow::kCast) state.at(x, y) = kShadeHorizontal;
    }
  const int g = options.boundary_gap;
  // Clean pixels: the whole neighbourhood in the same state, away from shadow edges (penumbra, registration).
  Image<std::uint8_t> clean(w, h, 1, 0), shade_mask(w, h, 1, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto s = state.at(x, y);
      if (s == kShadeHorizontal) shade_mask.at(x, y) = 1;
      if (s == kOther) continue;
      bool same = true;
      for (int dy = -g; dy <= g && same; ++dy)
        for (int dx = -g; dx <= g && same; ++dx)
          same = state.at(std::clamp(x + dx, 0, w - 1), std::clamp(y + dy, 0, h - 1)) == s && ids.at(std::clamp(x + dx, 0, w - 1), std::clamp(y + dy, 0, h - 1)) == ids.at(x, y);
      clean.at(x, y) = same;
    }
  // One pair per horizontal face: its clean shady pixels against its clean sunlit pixels within `band` of them
  // (the same surface, close by, so the same albedo as far as the model knows).
  const Image<std::uint8_t> near = dilate(shade_mask, options.band);
  struct Samples {
    std::vector<std::vector<double>> sun, shade;
    long sx = 0, sy = 0;
  };
  // Key: the face, and with options.block > 0 the block of the image within it (textured ground: each block
  // holds one albedo where a whole face would mix several).
  std::map<std::tuple<std::uint32_t, int, int>, Samples> faces;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!clean.at(x, y)) continue;
      const auto s = state.at(x, y);
      if (s == kSunHorizontal && !near.at(x, y)) continue;
      const int bx = options.block > 0 ? x / options.block : 0, by = options.block > 0 ? y / options.block : 0;
      auto& f = faces[{ids.at(x, y), bx, by}];
      if (f.sun.empty()) f.sun.resize(std::size_t(channels)), f.shade.resize(std::size_t(channels));
      for (int c = 0; c < channels; ++c) (s == kSunHorizontal ? f.sun : f.shade)[std::size_t(c)].push_back(image.at(x, y, c));
      if (s == kShadeHorizontal) {
        f.sx += x;
        f.sy += y;
      }
    }
  std::vector<SamplePair> pairs;
  for (const auto& [id, f] : faces) {
    if (int(f.sun[0].size()) < options.min_pixels || int(f.shade[0].size()) < options.min_pixels) continue;
    SamplePair p;
    p.x = int(f.sx / long(f.shade[0].size()));
    p.y = int(f.sy / long(f.shade[0].size()));
    for (int c = 0; c < channels; ++c) {
      p.sun.push_back(median(f.sun[std::size_t(c)]));
      p.shade.push_back(median(f.shade[std::size_t(c)]));
    }
    pairs.push_back(p);
  }
  return pairs;
}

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
    std::vector<double> ratios, suns;
    for (const auto& p : pairs) {
      if (!(p.sun[c] > 0)) throw Error("light fit: a sunlit sample is not positive (channel " + std::to_string(c) + ")");
      ratios.push_back(p.shade[c] / p.sun[c]);
      suns.push_back(p.sun[c]);
    }
    l.a = median(ratios);
    if (!(l.a < 1))
      throw Error("light fit: shady samples are as bright as sunlit ones (a = " + std::to_string(l.a) +
                  "): no shadow to fit, or the model's shadows fall where the image has none");
    l.b = (1 - l.a) / cos_theta1;
    const double spread = (quantile(suns, 0.9) - quantile(suns, 0.1)) / median(suns);
    auto one_albedo = [&] {
      l.single_albedo = true;
      l.u = 0;
      l.v = l.a;
      l.outliers = 0;
      l.v_standard_error = 0;
      double s = 0;
      for (const auto& p : pairs) s += std::pow(p.shade[c] - l.v * p.sun[c], 2);
      l.residual_rms = std::sqrt(s / double(pairs.size()));
    };
    if (pairs.size() < 3 || spread < options.min_albedo_spread) {
      one_albedo();
    } else {
      // Robust line shade = u + v·sun: Cauchy-weighted least squares, bounded, converged on the parameters.
      double u = 0, v = l.a, sigma = 0;
      bool converged = false;
      for (int iteration = 0; iteration < 50; ++iteration) {
        std::vector<double> residuals;
        for (const auto& p : pairs) residuals.push_back(std::abs(p.shade[c] - (u + v * p.sun[c])));
        sigma = std::max(robust_sigma(residuals), 1e-12 * median(suns));
        Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
        Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
        for (const auto& p : pairs) {
          const double r = p.shade[c] - (u + v * p.sun[c]);
          const double weight = iteration == 0 ? 1.0 : cauchy_weight(r, sigma);
          const Eigen::Vector2d row(1, p.sun[c]);
          normal += weight * row * row.transpose();
          rhs += weight * row * p.shade[c];
        }
        const Eigen::Vector2d next = normal.ldlt().solve(rhs);
        const double change = std::abs(next.x() - u) + std::abs(next.y() - v) * median(suns);
        u = next.x();
        v = next.y();
        if (iteration > 0 && change < 1e-9 * median(suns)) {
          converged = true;
          const Eigen::Matrix2d covariance = sigma * sigma * normal.inverse();
          l.v_standard_error = std::sqrt(covariance(1, 1));
          break;
        }
      }
      if (!converged) throw Error("light fit: the shady line did not converge in 50 iterations");
      if (!(v > 0)) throw Error("light fit: the shady intensity does not grow with albedo (v = " + std::to_string(v) + ")");
      l.u = u;
      l.v = v;
      double s = 0;
      std::size_t n = 0;
      for (const auto& p : pairs) {
        const double r = p.shade[c] - (u + v * p.sun[c]);
        if (std::abs(r) > 3 * sigma) {
          ++l.outliers;
          continue;
        }
        s += r * r;
        ++n;
      }
      l.residual_rms = n ? std::sqrt(s / double(n)) : 0;
      if (!(l.v_standard_error < options.max_v_relative_error * l.v)) one_albedo();
    }
    model.channels.push_back(l);
  }
  return model;
}

AlbedoResult pseudo_albedo(const Image<float>& image, const shadow::ShadowBuffer& shadow, const LightModel& light,
                           bool sky_view) {
  const int w = image.width, h = image.height, channels = image.channels;
  if (shadow.mask.width != w || shadow.mask.height != h) throw Error("albedo: image and shadow buffer differ in size");
  if (int(light.channels.size()) != channels && light.channels.size() != 1)
    throw Error("albedo: the light file has " + std::to_string(light.channels.size()) + " channels, the image " +
                std::to_string(channels));
  AlbedoResult out;
  out.albedo = Image<float>(w, h, channels, NAN);
  out.out_of_range = Image<std::uint8_t>(w, h, 1, 0);
  std::vector<double> values;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        const auto& l = light.channels[light.channels.size() == 1 ? 0 : std::size_t(c)];
        const double intensity = image.at(x, y, c);
        const auto m = shadow.mask.at(x, y);
        const double view = sky_view && std::isfinite(shadow.cos_up.at(x, y)) ? (1 + shadow.cos_up.at(x, y)) / 2 : 1.0;
        // intensity_of() solved for A; a + b·δ·cosθ near 0 leaves no albedo (flagged below).
        double a = NAN;
        if (m == shadow::kAttached || m == shadow::kCast) {
          a = (intensity - l.u) / (l.v * view);
        } else {
          const double denominator = intensity_of(l, 1.0, false, shadow.delta_cos.at(x, y), view);
          if (denominator > 1e-6) a = intensity / denominator;
        }
        out.albedo.at(x, y, c) = float(a);
        if (std::isfinite(a)) values.push_back(a);
      }
  // The paper's filter: values outside the histogram's normal range come from model errors (a wrong face or
  // shadow at that pixel).
  const double q1 = quantile(values, 0.25), q3 = quantile(values, 0.75);
  out.low = q1 - 3 * (q3 - q1);
  out.high = q3 + 3 * (q3 - q1);
  out.filtered = out.albedo;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool bad = false;
      for (int c = 0; c < channels; ++c) {
        const float a = out.albedo.at(x, y, c);
        bad |= !(a >= out.low && a <= out.high);
      }
      if (bad) out.out_of_range.at(x, y) = 255;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!out.out_of_range.at(x, y)) continue;
      for (int c = 0; c < channels; ++c) {
        std::vector<double> near;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h || out.out_of_range.at(xx, yy)) continue;
            near.push_back(out.albedo.at(xx, yy, c));
          }
        const float a = out.albedo.at(x, y, c);
        out.filtered.at(x, y, c) = !near.empty() ? float(median(near))
                                                 : float(std::isfinite(a) ? std::clamp(double(a), out.low, out.high) : NAN);
      }
    }
  return out;
}

AlbedoCheck check_albedo(const Image<float>& image, const Image<float>& albedo, const mesh::TriangleMesh& mesh,
                         const shadow::ShadowBuffer& shadow, std::uint32_t ground, std::uint32_t object, int gap) {
  const int w = image.width, h = image.height;
  const auto& ids = shadow.ids;
  auto object_at = [&](int x, int y) -> long {
    const auto id = ids.at(x, y);
    return id == 0 ? -1 : long(mesh.object_ids[id - 1]);
  };
  // Pixels whose neighbourhood shares their object and shadow state: no edges, no penumbra.
  auto interior = [&](int x, int y) {
    const long o = object_at(x, y);
    const auto m = shadow.mask.at(x, y);
    for (int dy = -gap; dy <= gap; ++dy)
      for (int dx = -gap; dx <= gap; ++dx) {
        const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
        if (object_at(xx, yy) != o || shadow.mask.at(xx, yy) != m) return false;
      }
    return true;
  };
  // Sunlit ground "next to" the cast shadow: within `band` pixels of it (a square dilation of the shadow).
  constexpr int band = 20;
  Image<std::uint8_t> cast(w, h, 1, 0);
  bool any_cast = false;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (object_at(x, y) == long(ground) && shadow.mask.at(x, y) == shadow::kCast) {
        cast.at(x, y) = 1;
        any_cast = true;
      }
  if (!any_cast) throw Error("albedo check: no cast shadow on the ground object in this view");
  const Image<std::uint8_t> near = dilate(cast, band);
  std::vector<double> gs_i, gl_i, gs_a, gl_a, fs_i, fl_i, fs_a, fl_a;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!interior(x, y)) continue;
      const long o = object_at(x, y);
      const auto m = shadow.mask.at(x, y);
      const double i = image.at(x, y), a = albedo.at(x, y);
      if (!std::isfinite(a)) continue;
      if (o == long(ground)) {
        if (m == shadow::kCast) { gs_i.push_back(i); gs_a.push_back(a); }
        if (m == shadow::kLit && near.at(x, y)) { gl_i.push_back(i); gl_a.push_back(a); }
      }
      if (o == long(object)) {
        if (m == shadow::kAttached) { fs_i.push_back(i); fs_a.push_back(a); }
        if (m == shadow::kLit) { fl_i.push_back(i); fl_a.push_back(a); }
      }
    }
  AlbedoCheck c;
  c.ground_shadow_original = median(gs_i);
  c.ground_sun_original = median(gl_i);
  c.ground_shadow_albedo = median(gs_a);
  c.ground_sun_albedo = median(gl_a);
  c.faces_shaded_original = median(fs_i);
  c.faces_sunlit_original = median(fl_i);
  c.faces_shaded_albedo = median(fs_a);
  c.faces_sunlit_albedo = median(fl_a);
  c.ground_shadow_px = gs_i.size();
  c.ground_sun_px = gl_i.size();
  c.faces_shaded_px = fs_i.size();
  c.faces_sunlit_px = fl_i.size();
  return c;
}

namespace {

struct Box {
  int x0, y0, x1, y1;
};

Box parse_box(const std::string& text) {
  Box b{};
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &b.x0, &b.y0, &b.x1, &b.y1, &tail) != 4 || b.x1 <= b.x0 || b.y1 <= b.y0)
    throw Error("region '" + text + "': expected x0,y0,x1,y1 with x1 > x0 and y1 > y0 (pixels, x1 and y1 excluded)");
  return b;
}

std::vector<double> region_median(const Image<float>& image, const Box& b) {
  if (b.x0 < 0 || b.y0 < 0 || b.x1 > image.width || b.y1 > image.height)
    throw Error("region " + std::to_string(b.x0) + "," + std::to_string(b.y0) + "," + std::to_string(b.x1) + "," +
                std::to_string(b.y1) + " leaves the " + std::to_string(image.width) + "x" + std::to_string(image.height) + " image");
  std::vector<double> out;
  for (int c = 0; c < image.channels; ++c) {
    std::vector<double> v;
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) v.push_back(image.at(x, y, c));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    out.push_back(v[v.size() / 2]);
  }
  return out;
}

}  // namespace

SamplePair pair_from_regions(const Image<float>& image, const std::string& sunlit, const std::string& shady) {
  return {region_median(image, parse_box(sunlit)), region_median(image, parse_box(shady)), 0, 0};
}

}  // namespace umbra::light
