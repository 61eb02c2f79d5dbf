#include "light/wall_pairs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/golden_section.hpp"
#include "core/robust.hpp"
#include "core/statistics.hpp"

namespace umbra::light {

std::vector<WallPair> wall_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadow,
                                 const Eigen::Vector3d& up, const FitOptions& options, const PixelTerms* terms,
                                 double vertical_deg, std::size_t most) {
  if (options.boundary_gap < 0) {
    FitOptions measured = options;
    measured.boundary_gap = measure_edge_width(image, mesh, shadow, up, options).gap;
    return wall_pairs(image, mesh, shadow, up, measured, terms, vertical_deg, most);
  }
  const int w = image.width, h = image.height, g = options.boundary_gap;
  const double vertical = std::sin(vertical_deg * M_PI / 180);
  // 1: sunlit wall, 2: shaded wall, 0: anything else.
  Image<std::uint8_t> state(w, h, 1, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto id = shadow.ids.at(x, y);
      if (id == 0 || std::abs(mesh.face_normal(id - 1).dot(up)) > vertical) continue;
      bool saturated = false;
      for (int c = 0; c < image.channels; ++c) saturated |= !(image.at(x, y, c) < options.saturation);
      if (saturated) continue;
      const auto m = shadow.mask.at(x, y);
      if (m == shadow::kLit && shadow.delta_cos.at(x, y) >= 0.1) state.at(x, y) = 1;
      if (m == shadow::kAttached || m == shadow::kCast) state.at(x, y) = 2;
    }
  std::map<std::uint32_t, std::array<std::vector<std::pair<int, int>>, 2>> sides;
  for (int y = g; y < h - g; ++y)
    for (int x = g; x < w - g; ++x) {
      const auto s = state.at(x, y);
      if (!s) continue;
      bool clean = true;
      for (int dy = -g; dy <= g && clean; ++dy)
        for (int dx = -g; dx <= g && clean; ++dx)
          clean = state.at(x + dx, y + dy) == s && shadow.ids.at(x + dx, y + dy) == shadow.ids.at(x, y);
      if (!clean) continue;
      const auto object = mesh.object_ids.empty() ? 0u : mesh.object_ids[shadow.ids.at(x, y) - 1];
      sides[object][s - 1].push_back({x, y});
    }
  const std::size_t least = std::size_t(std::max(options.min_pixels, 20));
  const std::size_t channels = std::size_t(image.channels);
  // The bounced light by order where the terms keep it (the white level's fit), else as one order: exact for the
  // white level it was made at.
  const bool by_order = terms && !terms->sky_orders.empty();
  const bool bounced = by_order || (terms && !terms->from_sky.pixels.empty());
  const std::size_t orders = by_order ? terms->sky_orders.size() : bounced ? 1 : 0;
  auto take = [&](const std::vector<std::pair<int, int>>& at) {
    std::vector<WallPixel> out;
    const std::size_t n = std::min(most, at.size());
    for (std::size_t i = 0; i < n; ++i) {
      const auto [x, y] = at[i * at.size() / n];
      WallPixel px;
      for (std::size_t c = 0; c < channels; ++c) px.value.push_back(image.at(x, y, int(c)));
      for (std::size_t k = 0; k < orders; ++k)
        for (std::size_t c = 0; c < channels; ++c) {
          px.sky_orders.push_back(by_order ? terms->sky_orders[k].at(x, y, int(c)) : terms->from_sky.at(x, y, int(c)));
          px.sun_orders.push_back(by_order ? terms->sun_orders[k].at(x, y, int(c)) : terms->from_sun.at(x, y, int(c)));
        }
      px.visibility = terms ? float(terms->visibility_at(x, y)) : 1.0f;
      px.cos = shadow.delta_cos.at(x, y);
      out.push_back(px);
    }
    return out;
  };
  std::vector<WallPair> out;
  for (const auto& [object, side] : sides) {
    if (side[0].size() < least || side[1].size() < least) continue;
    out.push_back({object, take(side[0]), take(side[1])});
  }
  return out;
}

namespace {

double median_albedo(const std::vector<WallPixel>& side, std::size_t c, double a, double b, double q) {
  const std::size_t channels = side.front().value.size(), orders = side.front().sky_orders.size() / channels;
  std::vector<double> albedo;
  albedo.reserve(side.size());
  for (const auto& px : side) {
    double light = a * px.visibility + b * px.cos, power = 1;
    for (std::size_t k = 0; k < orders; ++k) {
      power *= q;  // the light bounced k + 1 times is of degree k + 1 in the reflectance
      light += power * (a * px.sky_orders[k * channels + c] + b * px.sun_orders[k * channels + c]);
    }
    if (light > 0) albedo.push_back(px.value[c] / light);
  }
  return median(albedo);
}

}  // namespace

double wall_log_ratio(const WallPair& wall, std::size_t c, double a, double b, double q) {
  const double r = std::log(median_albedo(wall.shade, c, a, b, q) / median_albedo(wall.sun, c, a, b, q));
  return std::isfinite(r) ? r : 1.0;
}

LightModel fit_light_from_walls(const std::vector<WallPair>& walls, double cos_theta1, double most_scatter) {
  if (!(cos_theta1 >= 0.02))
    throw Error("light fit: grazing sun (cos of the incidence on horizontal ground " + std::to_string(cos_theta1) +
                "): b = (1 - a) / cos is undefined; fit at a higher sun or give a and b");
  if (walls.empty()) throw Error("light fit: no horizontal surface has both sunlit and shady pixels away from shadow edges, "
                                 "and no object has walls both in sun and in shade");
  if (walls.size() < kLeastWallPairs)
    throw Error("light fit: no horizontal surface has both sunlit and shady pixels away from shadow edges, and only " +
                std::to_string(walls.size()) + " object(s) show walls both in sun and in shade (" +
                std::to_string(kLeastWallPairs) + " needed to fit the light from walls)");
  LightModel model;
  model.cos_theta1 = cos_theta1;
  const std::size_t channels = walls.front().sun.front().value.size();
  for (std::size_t c = 0; c < channels; ++c) {
    auto residuals = [&](double a) {
      std::vector<double> r;
      for (const auto& w : walls) r.push_back(wall_log_ratio(w, c, a, (1 - a) / cos_theta1));
      return r;
    };
    // The grid's best by the median residual, then Cauchy's loss at that residual scale.
    constexpr int kGrid = 50;
    double best = 0.5, best_score = INFINITY;
    for (int i = 0; i < kGrid; ++i) {
      const double a = (i + 0.5) / kGrid;
      const double score = robust_sigma(residuals(a));
      if (score < best_score) best_score = score, best = a;
    }
    if (!(best_score <= most_scatter))
      throw Error("light fit: no horizontal surface has a shadow, and the " + std::to_string(walls.size()) +
                  " wall pairs do not agree on a light (channel " + std::to_string(c) + ": their sun/shade albedo ratios scatter by " +
                  shown(best_score) + " in log at best, more than " + shown(most_scatter) +
                  "): the walls are not of one material, or the model's shadows are not the photo's");
    const double scale = std::max(best_score, 1e-4);
    auto cost = [&](double a) {
      double total = 0;
      for (const double e : residuals(a)) total += std::log1p(std::pow(e / (kCauchyScale * scale), 2));
      return total;
    };
    const auto refined =
        golden_section_minimum(cost, std::max(best - 1.0 / kGrid, 0.0), std::min(best + 1.0 / kGrid, 0.999), 1e-5, 40);
    ChannelLight l;
    l.a = refined.x;
    l.b = (1 - l.a) / cos_theta1;
    l.u = 0;
    l.v = l.a;
    l.single_albedo = true;
    l.pairs = walls.size();
    l.residual_rms = scale;
    model.channels.push_back(l);
  }
  model.notes.push_back("no horizontal surface has a shadow: a from " + std::to_string(walls.size()) +
                        " wall pairs (an object's sunlit walls against its shaded ones, one material)");
  return model;
}

}  // namespace umbra::light
