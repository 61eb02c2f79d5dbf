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
#include "core/mask.hpp"

namespace umbra::light {

nlohmann::json LightTerms::to_json() const {
  return {{"sky", sky}, {"bounces", bounces}, {"rays", rays}, {"spacing", spacing}, {"target_samples", target_samples},
          {"white", white}, {"sun_disc_deg", sun_disc.diameter_deg}, {"sun_rays", sun_disc.rays}};
}

LightTerms LightTerms::from_json(const nlohmann::json& j, const std::string& where) {
  LightTerms t;
  if (!j.is_object()) throw Error(located(where, "", "terms: expected an object"));
  if (j.contains("sky")) {
    if (!j["sky"].is_string() || (j["sky"] != "none" && j["sky"] != "up" && j["sky"] != "rays"))
      throw Error(located(where, "", "terms.sky: expected \"none\", \"up\" or \"rays\""));
    t.sky = j["sky"].get<std::string>();
  }
  auto integer = [&](const char* name, int lo, int hi, int fallback) {
    if (!j.contains(name)) return fallback;
    if (!j[name].is_number_integer() || j[name].get<long long>() < lo || j[name].get<long long>() > hi)
      throw Error(located(where, "", std::string("terms.") + name + ": expected an integer in [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "]"));
    return j[name].get<int>();
  };
  t.bounces = integer("bounces", 0, 64, 0);
  t.rays = integer("rays", 1, 65536, 64);
  t.target_samples = std::size_t(integer("target_samples", 1, 100000000, 200000));
  if (j.contains("spacing")) {
    if (!j["spacing"].is_number() || !(j["spacing"].get<double>() >= 0) || !std::isfinite(j["spacing"].get<double>()))
      throw Error(located(where, "", "terms.spacing: expected a finite number >= 0 (0: chosen from target_samples)"));
    t.spacing = j["spacing"].get<double>();
  }
  if (j.contains("white")) {
    if (!j["white"].is_array()) throw Error(located(where, "", "terms.white: expected an array of positive numbers"));
    for (const auto& w : j["white"]) {
      if (!w.is_number() || !(w.get<double>() > 0) || !std::isfinite(w.get<double>()))
        throw Error(located(where, "", "terms.white: expected positive finite numbers (a white surface's image value)"));
      t.white.push_back(w.get<double>());
    }
  }
  if (t.bounces > 0 && t.white.empty())
    throw Error(located(where, "", "terms.bounces: bounced light needs terms.white (a white surface's image value)"));
  if (j.contains("sun_disc_deg")) {
    const auto& d = j["sun_disc_deg"];
    if (!d.is_number() || !(d.get<double>() >= 0 && d.get<double>() <= 5))
      throw Error(located(where, "", "terms.sun_disc_deg: expected the sun's angular diameter in [0, 5] degrees (0: a point)"));
    t.sun_disc.diameter_deg = d.get<double>();
  }
  t.sun_disc.rays = integer("sun_rays", 4, 1024, 32);
  return t;
}

nlohmann::json LightModel::to_json() const {
  nlohmann::json channels_json = nlohmann::json::array();
  for (const auto& c : channels)
    channels_json.push_back({{"a", c.a}, {"b", c.b}, {"u", c.u}, {"v", c.v}, {"pairs", c.pairs},
                             {"outliers", c.outliers}, {"residual_rms", c.residual_rms},
                             {"v_standard_error", c.v_standard_error}, {"single_albedo", c.single_albedo}});
  return {{"cos_theta1", cos_theta1}, {"channels", channels_json}, {"terms", terms.to_json()}, {"notes", notes}};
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
  if (j.contains("terms")) m.terms = LightTerms::from_json(j["terms"], where);
  if (!m.terms.white.empty() && m.terms.white.size() != 1 && m.terms.white.size() != m.channels.size())
    throw Error(located(where, "", "terms.white: expected one value or one per channel (" + std::to_string(m.channels.size()) + ")"));
  return m;
}

LightModel LightModel::read(const std::string& path) {
  return from_json(read_json_file(path), path);  // the whole file: valid JSON followed by anything is refused
}

AlbedoResult pseudo_albedo(const Image<float>& image, const shadow::ShadowBuffer& shadow, const LightModel& light,
                           const PixelTerms* terms) {
  const int w = image.width, h = image.height, channels = image.channels;
  if (shadow.mask.width != w || shadow.mask.height != h) throw Error("albedo: image and shadow buffer differ in size");
  if (int(light.channels.size()) != channels && light.channels.size() != 1)
    throw Error("albedo: the light file has " + std::to_string(light.channels.size()) + " channels, the image " +
                std::to_string(channels));
  if (light.terms.needs_field() && !terms)
    throw Error("albedo: the light's terms (sky " + light.terms.sky + ", " + std::to_string(light.terms.bounces) +
                " bounces) need their sky field");
  if (terms && !terms->visibility.pixels.empty() && (terms->visibility.width != w || terms->visibility.height != h))
    throw Error("albedo: image and sky terms differ in size");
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
        double view = 1.0, bounced = 0.0;
        if (terms) {
          view = terms->visibility_at(x, y);
          bounced = terms->bounce_at(x, y, c, l);
        } else if (light.terms.sky == "up" && std::isfinite(shadow.cos_up.at(x, y))) {
          view = (1 + shadow.cos_up.at(x, y)) / 2;
        }
        // intensity_of() solved for A; a light near 0 leaves no albedo (flagged below).
        const bool in_shade = m == shadow::kAttached || m == shadow::kCast;
        const double offset = in_shade ? l.u : 0.0;
        const double denominator = intensity_of(l, 1.0, in_shade, shadow.delta_cos.at(x, y), view, bounced) - offset;
        const double a = denominator > 1e-6 ? (intensity - offset) / denominator / light.terms.white_of(std::size_t(c)) : NAN;
        out.albedo.at(x, y, c) = float(a);
        if (std::isfinite(a)) values.push_back(a);
      }
  // The paper's filter: values outside the histogram's normal range come from model errors (a wrong face or
  // shadow at that pixel). A reflectance's normal range is [0, 1] (5% either side for noise). Otherwise the range
  // reaches half the 1-99% span beyond those quantiles: the interquartile rule would cut the bright walls that
  // fill a tenth of an image of darker ground, as though they were errors.
  if (!light.terms.white.empty()) {
    out.low = -0.05;
    out.high = 1.05;
  } else {
    const double q01 = quantile(values, 0.01), q99 = quantile(values, 0.99);
    out.low = q01 - 0.5 * (q99 - q01);
    out.high = q99 + 0.5 * (q99 - q01);
  }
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
  const Image<std::uint8_t> near = dilate_square(cast, band);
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
  SamplePair pair;
  pair.sun = region_median(image, parse_box(sunlit));
  pair.shade = region_median(image, parse_box(shady));
  return pair;
}

}  // namespace umbra::light
