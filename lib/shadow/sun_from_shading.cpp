#include "shadow/sun_from_shading.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::shadow {

namespace {

struct Sample {
  Eigen::Vector3d point, normal;  // normal faces the viewer
  float log_luminance = 0;
};

struct Pair {
  std::uint32_t a, b;  // indices into the samples
};

struct Prepared {
  std::vector<Sample> samples;
  std::vector<Pair> pairs;
};

Prepared prepare(const raycast::Scene& scene, const ShadingImage& image, const ShadingOptions& o) {
  const auto& s = *image.sensor;
  const int step = std::max(o.step, 1), gw = s.width() / step, gh = s.height() / step;
  std::vector<int> index(std::size_t(gw) * gh, -1);
  // Saturation relative to the image's largest value: photos on 0..1, radiances on their own scale.
  float top = 0;
  for (const float v : image.luminance.pixels)
    if (std::isfinite(v)) top = std::max(top, v);
  const float saturated_at = float(o.saturation) * top;
  std::vector<double> depth(index.size(), NAN);
  Prepared out;
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const Eigen::Vector2d centre(gx * step + step / 2.0, gy * step + step / 2.0);
      const auto ray = s.ray(centre);
      if (!ray) continue;
      const auto hit = scene.intersect(ray->origin, ray->direction);
      if (!hit) continue;
      double sum = 0;
      bool saturated = false;
      for (int y = gy * step; y < (gy + 1) * step; ++y)
        for (int x = gx * step; x < (gx + 1) * step; ++x) {
          const float v = image.luminance.at(x, y);
          saturated = saturated || v >= saturated_at;
          sum += v;
        }
      const double mean = sum / (step * step);
      if (saturated || !(mean > 1e-6 * top)) continue;
      Sample sample;
      sample.point = ray->origin + hit->distance * ray->direction;
      sample.normal = hit->geometric_normal.dot(ray->direction) > 0 ? -hit->geometric_normal : hit->geometric_normal;
      sample.log_luminance = float(std::log(mean));
      index[std::size_t(gy) * gw + gx] = int(out.samples.size());
      depth[std::size_t(gy) * gw + gx] = hit->distance;
      out.samples.push_back(sample);
    }
  // Neighbours on one surface: no occlusion step between them.
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int a = index[std::size_t(gy) * gw + gx];
      if (a < 0) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (gx + dx >= gw || gy + dy >= gh) continue;
        const std::size_t j = std::size_t(gy + dy) * gw + gx + dx;
        const int b = index[j];
        if (b < 0) continue;
        const double da = depth[std::size_t(gy) * gw + gx], db = depth[j];
        if (std::abs(da - db) > 0.02 * std::min(da, db)) continue;
        out.pairs.push_back({std::uint32_t(a), std::uint32_t(b)});
      }
    }
  return out;
}

struct Score {
  double t = -INFINITY, mean = 0;
  std::size_t n = 0;
};

Score score(const raycast::Scene& scene, const std::vector<Prepared>& images, const Eigen::Vector3d& sun, double offset) {
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (const auto& img : images) {
    std::vector<std::uint8_t> lit(img.samples.size(), 0);
    tbb::parallel_for(std::size_t(0), img.samples.size(), [&](std::size_t i) {
      const auto& s = img.samples[i];
      lit[i] = s.normal.dot(sun) > 0 && !blocked_toward_sun(scene, s.point, s.normal, sun, offset);
    });
    for (const auto& p : img.pairs) {
      if (lit[p.a] == lit[p.b]) continue;
      const double step = lit[p.a] ? img.samples[p.a].log_luminance - img.samples[p.b].log_luminance
                                   : img.samples[p.b].log_luminance - img.samples[p.a].log_luminance;
      sum += step, sum2 += step * step, ++n;
    }
  }
  Score out;
  out.n = n;
  if (n < 10) return out;
  out.mean = sum / n;
  const double sd = std::sqrt(std::max(sum2 / n - out.mean * out.mean, 1e-12));
  out.t = out.mean / (sd / std::sqrt(double(n)));
  return out;
}

}  // namespace

ShadingFit sun_from_shading(const raycast::Scene& scene, const std::vector<ShadingImage>& images,
                            const Eigen::Vector3d& up_in, const ShadingOptions& o) {
  std::vector<Prepared> prepared;
  std::size_t samples = 0;
  for (const auto& image : images) {
    prepared.push_back(prepare(scene, image, o));
    samples += prepared.back().samples.size();
  }
  if (samples == 0) throw Error("sun from shading: no image sample lies on the model");
  const double offset = shadow_ray_offset(scene.mesh(), o.relative_offset);
  const Eigen::Vector3d up = up_in.normalized(), e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  auto direction = [&](double az, double el) {
    return (std::cos(el) * (std::cos(az) * e1 + std::sin(az) * e2) + std::sin(el) * up).normalized();
  };
  const double deg = M_PI / 180;
  struct Tried {
    Eigen::Vector3d d;
    Score s;
  };
  std::vector<Tried> tried;
  auto evaluate = [&](double az, double el) {
    if (el < o.min_elevation_deg * deg || el > 89.5 * deg) return;
    const Eigen::Vector3d d = direction(az, el);
    tried.push_back({d, score(scene, prepared, d, offset)});
  };
  // The whole sky on a grid of about coarse_deg, then finer grids around the best.
  const double c = o.coarse_deg * deg;
  for (double el = o.min_elevation_deg * deg; el < 89.5 * deg; el += c) {
    const int n_az = std::max(4, int(std::round(2 * M_PI * std::cos(el) / c)));
    for (int k = 0; k < n_az; ++k) evaluate(2 * M_PI * k / n_az, el);
  }
  auto best_of = [&]() {
    return *std::max_element(tried.begin(), tried.end(), [](const Tried& a, const Tried& b) { return a.s.t < b.s.t; });
  };
  double spacing = c;
  for (int level = 0; level < o.levels; ++level) {
    const Tried best = best_of();
    const double el0 = std::asin(std::clamp(best.d.dot(up), -1.0, 1.0));
    const double az0 = std::atan2(best.d.dot(e2), best.d.dot(e1));
    spacing /= 3;
    for (int i = -6; i <= 6; ++i)
      for (int j = -6; j <= 6; ++j) evaluate(az0 + i * spacing / std::max(std::cos(el0), 0.05), el0 + j * spacing);
  }
  const Tried best = best_of();
  ShadingFit fit;
  fit.toward_sun = best.d;
  fit.score = best.s.t;
  fit.boundary_pairs = best.s.n;
  fit.mean_step = best.s.mean;
  fit.evaluated = tried.size();
  for (const auto& t : tried)
    if (t.s.t >= best.s.t - 1)
      fit.spread_deg = std::max(fit.spread_deg, std::acos(std::clamp(t.d.dot(best.d), -1.0, 1.0)) / deg);
  return fit;
}

nlohmann::json sun_from_shading_report(const raycast::Scene& scene, const std::vector<ShadingImage>& images,
                                       const std::vector<std::string>& names, const Eigen::Vector3d& up,
                                       const ShadingOptions& options) {
  if (images.empty()) throw Error("--from-shading: no view with an image (check --view)");
  auto describe = [&](const ShadingFit& f) {
    const Eigen::Vector3d& d = f.toward_sun;
    return nlohmann::json{{"toward_sun_frame", {d.x(), d.y(), d.z()}},
                          {"elevation_above_up_deg", std::asin(std::clamp(d.dot(up), -1.0, 1.0)) * 180 / M_PI},
                          {"t_score", f.score}, {"boundary_pairs", f.boundary_pairs}, {"mean_log_step", f.mean_step},
                          {"spread_deg", f.spread_deg}, {"directions_evaluated", f.evaluated}};
  };
  nlohmann::json out = {{"up", {up.x(), up.y(), up.z()}}, {"views", nlohmann::json::array()}};
  for (std::size_t i = 0; i < images.size(); ++i) {
    auto j = describe(sun_from_shading(scene, {images[i]}, up, options));
    j["name"] = names[i];
    out["views"].push_back(j);
  }
  out["all"] = describe(sun_from_shading(scene, images, up, options));
  return out;
}

}  // namespace umbra::shadow
