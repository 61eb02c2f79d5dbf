#include "eval/light_score.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "io/image.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::eval {

namespace {

// Accumulates one class's errors.
struct Accumulator {
  int channels = 0;
  double peak = 1;
  std::size_t pixels = 0;
  double squared = 0, absolute = 0, squared_srgb8 = 0;
  std::vector<std::vector<double>> ratios;
  void add(const Image<float>& a, const Image<float>& b, int x, int y) {
    if (ratios.empty()) ratios.resize(std::size_t(channels));
    ++pixels;
    for (int c = 0; c < channels; ++c) {
      const double d = double(a.at(x, y, c)) - b.at(x, y, c);
      squared += d * d;
      absolute += std::abs(d);
      const double e = encoded(a.at(x, y, c)) - encoded(b.at(x, y, c));
      squared_srgb8 += e * e;
      if (b.at(x, y, c) > 1e-6) ratios[std::size_t(c)].push_back(a.at(x, y, c) / b.at(x, y, c));
    }
  }
  ClassScore score() const {
    ClassScore s;
    s.pixels = pixels;
    if (!pixels) return s;
    const double n = double(pixels) * channels;
    s.rmse = std::sqrt(squared / n);
    s.psnr_db = s.rmse > 0 ? 20 * std::log10(peak / s.rmse) : INFINITY;
    s.psnr_srgb8_db = squared_srgb8 > 0 ? 20 * std::log10(255 / std::sqrt(squared_srgb8 / n)) : INFINITY;
    s.mae = absolute / n;
    for (const auto& r : ratios) s.median_ratio.push_back(r.empty() ? NAN : median(r));
    return s;
  }
  double encoded(float v) const { return std::round(255 * io::srgb_from_linear(float(v / peak))); }
};

void check_sizes(const Image<float>& a, const Image<float>& b, const ViewClasses& classes, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw Error(std::string(what) + ": the image is " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                ", the reference " + std::to_string(b.width) + "x" + std::to_string(b.height));
  if (a.channels != b.channels)
    throw Error(std::string(what) + ": the image has " + std::to_string(a.channels) + " channels, the reference " +
                std::to_string(b.channels));
  if (classes.surface.width != a.width || classes.surface.height != a.height || classes.mask.width != a.width ||
      classes.mask.height != a.height)
    throw Error(std::string(what) + ": the view's buffers and the image differ in size");
}

// Pixels within `radius` of a change of surface or shadow state.
Image<std::uint8_t> edges(const ViewClasses& classes, int radius) {
  const int w = classes.surface.width, h = classes.surface.height;
  Image<std::uint8_t> out(w, h, 1, 0);
  const bool old = !classes.old_mask.pixels.empty();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool edge = false;
      for (int dy = -radius; dy <= radius && !edge; ++dy)
        for (int dx = -radius; dx <= radius && !edge; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          edge = classes.surface.at(xx, yy) != classes.surface.at(x, y) || classes.mask.at(xx, yy) != classes.mask.at(x, y) ||
                 (old && classes.old_mask.at(xx, yy) != classes.old_mask.at(x, y));
        }
      out.at(x, y) = edge;
    }
  return out;
}

bool finite_pixel(const Image<float>& a, const Image<float>& b, int x, int y) {
  for (int c = 0; c < a.channels; ++c)
    if (!std::isfinite(a.at(x, y, c)) || !std::isfinite(b.at(x, y, c))) return false;
  return true;
}

}  // namespace

nlohmann::json ClassScore::to_json() const {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json ratio = nlohmann::json::array();
  for (const double r : median_ratio) ratio.push_back(number(r));
  return {{"pixels", pixels}, {"rmse", number(rmse)}, {"psnr_db", number(psnr_db)}, {"mae", number(mae)},
          {"psnr_srgb8_db", number(psnr_srgb8_db)}, {"median_ratio", ratio}};
}

nlohmann::json RelightScore::to_json() const {
  return {{"sunlit", sunlit.to_json()}, {"shade", shade.to_json()}, {"sunlit_was_sunlit", sunlit_was_sunlit.to_json()},
          {"sunlit_was_shade", sunlit_was_shade.to_json()}, {"shade_was_sunlit", shade_was_sunlit.to_json()},
          {"shade_was_shade", shade_was_shade.to_json()}, {"all", all.to_json()}, {"edge_pixels", edge_pixels},
          {"unmapped_pixels", unmapped_pixels}};
}

nlohmann::json AlbedoScore::to_json() const {
  return {{"sunlit", sunlit.to_json()}, {"shade", shade.to_json()}, {"all", all.to_json()}, {"edge_pixels", edge_pixels}};
}

ViewClasses view_classes(const raycast::Scene& scene, const sensor::Sensor& sensor, const Eigen::Vector3d& toward_sun,
                         const std::optional<Eigen::Vector3d>& old_sun) {
  const auto& mesh = scene.mesh();
  // One label per object and plane (normal to 0.01, offset to 1e-4 of the extent).
  const auto [lo, hi] = mesh.bounds();
  const double extent = std::max((hi - lo).norm(), 1e-12);
  std::map<std::tuple<std::uint32_t, long, long, long, long>, std::uint32_t> planes;
  std::vector<std::uint32_t> label(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3d n = mesh.face_normal(f);
    const double d = n.dot(mesh.vertices[mesh.faces[f][0]] - lo) / extent;
    const auto key = std::make_tuple(mesh.object_ids.empty() ? 0u : mesh.object_ids[f], std::lround(n.x() * 100),
                                     std::lround(n.y() * 100), std::lround(n.z() * 100), std::lround(d * 1e4));
    label[f] = planes.emplace(key, std::uint32_t(planes.size() + 1)).first->second;
  }
  ViewClasses out;
  const auto now = shadow::render_shadow_buffer(scene, sensor, toward_sun);
  out.mask = now.mask;
  out.surface = Image<std::uint32_t>(now.ids.width, now.ids.height, 1, 0);
  for (std::size_t i = 0; i < now.ids.pixels.size(); ++i)
    out.surface.pixels[i] = now.ids.pixels[i] ? label[now.ids.pixels[i] - 1] : 0;
  if (old_sun) out.old_mask = shadow::render_shadow_buffer(scene, sensor, *old_sun).mask;
  return out;
}

RelightScore score_relight(const Image<float>& relit, const Image<float>& reference, const ViewClasses& classes,
                           int edge_radius, double peak) {
  if (!(peak > 0) || !std::isfinite(peak)) throw Error("relight score: the peak must be a positive number");
  check_sizes(relit, reference, classes, "relight score");
  if (classes.old_mask.width != relit.width || classes.old_mask.height != relit.height)
    throw Error("relight score: the shadow mask under the sources' sun differs in size");
  if (!classes.unmapped.pixels.empty() && (classes.unmapped.width != relit.width || classes.unmapped.height != relit.height))
    throw Error("relight score: the render's mask and the image differ in size");
  const auto edge = edges(classes, edge_radius);
  std::vector<Accumulator> acc(7);
  for (auto& a : acc) {
    a.channels = relit.channels;
    a.peak = peak;
  }
  RelightScore out;
  for (int y = 0; y < relit.height; ++y)
    for (int x = 0; x < relit.width; ++x) {
      const auto m = classes.mask.at(x, y), old = classes.old_mask.at(x, y);
      if (m == shadow::kNoModel || classes.surface.at(x, y) == 0 || !finite_pixel(relit, reference, x, y)) continue;
      if (!classes.unmapped.pixels.empty() && classes.unmapped.at(x, y)) {
        ++out.unmapped_pixels;
        continue;
      }
      if (edge.at(x, y)) {
        ++out.edge_pixels;
        continue;
      }
      const bool lit = shadow::sees_sun(m), was_lit = shadow::sees_sun(old);
      acc[lit ? 0 : 1].add(relit, reference, x, y);
      acc[2 + (lit ? 0 : 2) + (was_lit ? 0 : 1)].add(relit, reference, x, y);
      acc[6].add(relit, reference, x, y);
    }
  out.sunlit = acc[0].score();
  out.shade = acc[1].score();
  out.sunlit_was_sunlit = acc[2].score();
  out.sunlit_was_shade = acc[3].score();
  out.shade_was_sunlit = acc[4].score();
  out.shade_was_shade = acc[5].score();
  out.all = acc[6].score();
  return out;
}

AlbedoScore score_albedo(const Image<float>& albedo, const Image<float>& reference, const ViewClasses& classes,
                         int edge_radius) {
  check_sizes(albedo, reference, classes, "albedo score");
  const auto edge = edges(classes, edge_radius);
  std::vector<Accumulator> acc(3);
  for (auto& a : acc) a.channels = albedo.channels;
  AlbedoScore out;
  for (int y = 0; y < albedo.height; ++y)
    for (int x = 0; x < albedo.width; ++x) {
      const auto m = classes.mask.at(x, y);
      if (m == shadow::kNoModel || classes.surface.at(x, y) == 0 || !finite_pixel(albedo, reference, x, y)) continue;
      if (edge.at(x, y)) {
        ++out.edge_pixels;
        continue;
      }
      acc[shadow::sees_sun(m) ? 0 : 1].add(albedo, reference, x, y);
      acc[2].add(albedo, reference, x, y);
    }
  out.sunlit = acc[0].score();
  out.shade = acc[1].score();
  out.all = acc[2].score();
  return out;
}

RelightParts split_relight(const Image<float>& relit, const Image<float>& albedo_layer, const Image<float>& reference,
                           const Image<float>& reference_albedo) {
  for (const auto* other : {&albedo_layer, &reference, &reference_albedo})
    if (other->width != relit.width || other->height != relit.height || other->channels != relit.channels)
      throw Error("light score: the albedo layer, the reference and its albedo pass must have the relit view's size and "
                  "channels (" + std::to_string(relit.width) + " x " + std::to_string(relit.height) + ", " +
                  std::to_string(relit.channels) + ")");
  RelightParts out{Image<float>(relit.width, relit.height, relit.channels, NAN),
                   Image<float>(relit.width, relit.height, relit.channels, NAN)};
  for (std::size_t i = 0; i < relit.pixels.size(); ++i) {
    const float mapped = albedo_layer.pixels[i], truth = reference_albedo.pixels[i];
    if (!(mapped >= 1e-3f && truth >= 1e-3f)) continue;
    out.light_only.pixels[i] = relit.pixels[i] / mapped * truth;
    out.albedo_only.pixels[i] = mapped * reference.pixels[i] / truth;
  }
  return out;
}

}  // namespace umbra::eval
