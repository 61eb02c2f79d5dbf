#include "core/statistics.hpp"
#include "register/edge_alignment.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"
#include "register/edges.hpp"

namespace umbra::registration {

namespace {

constexpr double kSaturation = 4;  // in median gradient magnitudes

struct EdgePixel {
  int x, y;
  float nx, ny;  // unit normal of the model boundary
};

// Boundary pixels with the normal of their line, from the structure tensor of the blurred boundary map (lines
// have no sign, tensors do not need one); corners and crossings, where no single normal holds, are left out.
std::vector<EdgePixel> boundary_pixels(const Image<float>& boundaries, int border) {
  const int w = boundaries.width, h = boundaries.height;
  const Image<float> soft = blur(boundaries, 2);
  Image<float> jxx(w, h, 1, 0.f), jxy(w, h, 1, 0.f), jyy(w, h, 1, 0.f);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const float gx = 0.5f * (soft.at(x + 1, y) - soft.at(x - 1, y)), gy = 0.5f * (soft.at(x, y + 1) - soft.at(x, y - 1));
      jxx.at(x, y) = gx * gx;
      jxy.at(x, y) = gx * gy;
      jyy.at(x, y) = gy * gy;
    }
  jxx = blur(jxx, 2);
  jxy = blur(jxy, 2);
  jyy = blur(jyy, 2);
  std::vector<EdgePixel> edges;
  for (int y = border + 1; y + border + 1 < h; ++y)
    for (int x = border + 1; x + border + 1 < w; ++x) {
      if (boundaries.at(x, y) <= 0) continue;
      const double a = jxx.at(x, y), b = jxy.at(x, y), c = jyy.at(x, y);
      if (!(a + c > 0)) continue;
      const double coherence = std::sqrt((a - c) * (a - c) + 4 * b * b) / (a + c);
      if (coherence < 0.5) continue;
      const double angle = 0.5 * std::atan2(2 * b, a - c);
      edges.push_back({x, y, float(std::cos(angle)), float(std::sin(angle))});
    }
  return edges;
}

}  // namespace

PhotoGradient photo_gradient(const Image<float>& photo) {
  const int w = photo.width, h = photo.height;
  const Image<float> g = blur(photo, 1);
  PhotoGradient out{Image<float>(w, h, 1, 0.f), Image<float>(w, h, 1, 0.f), 1};
  std::vector<float> magnitudes;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      out.gx.at(x, y) = ((g.at(x + 1, y - 1) + 2 * g.at(x + 1, y) + g.at(x + 1, y + 1)) -
                         (g.at(x - 1, y - 1) + 2 * g.at(x - 1, y) + g.at(x - 1, y + 1))) / 8;
      out.gy.at(x, y) = ((g.at(x - 1, y + 1) + 2 * g.at(x, y + 1) + g.at(x + 1, y + 1)) -
                         (g.at(x - 1, y - 1) + 2 * g.at(x, y - 1) + g.at(x + 1, y - 1))) / 8;
      magnitudes.push_back(std::hypot(out.gx.at(x, y), out.gy.at(x, y)));
    }
  if (!magnitudes.empty()) {
    auto mid = magnitudes.begin() + std::ptrdiff_t(magnitudes.size() / 2);
    std::nth_element(magnitudes.begin(), mid, magnitudes.end());
    out.unit = std::max(double(*mid), 1e-12);
    auto high = magnitudes.begin() + std::ptrdiff_t(magnitudes.size() * 9 / 10);
    std::nth_element(magnitudes.begin(), high, magnitudes.end());
    // Images of mostly flat regions (synthetic ones) have a tiny median: saturate no lower than their edges.
    out.saturation = std::max(kSaturation, double(*high) / out.unit);
  }
  return out;
}

namespace {

float bilinear(const Image<float>& im, double x, double y) {
  const int x0 = std::clamp(int(std::floor(x)), 0, im.width - 2), y0 = std::clamp(int(std::floor(y)), 0, im.height - 2);
  const double fx = x - x0, fy = y - y0;
  return float((1 - fy) * ((1 - fx) * im.at(x0, y0) + fx * im.at(x0 + 1, y0)) +
               fy * ((1 - fx) * im.at(x0, y0 + 1) + fx * im.at(x0 + 1, y0 + 1)));
}

}  // namespace

EdgeResiduals edge_residuals(const Image<float>& photo, const Image<float>& boundaries, int reach,
                             double min_strength) {
  if (photo.width != boundaries.width || photo.height != boundaries.height)
    throw Error("edge residuals: the photo and the model's boundary map differ in size");
  return edge_residuals(photo_gradient(photo), boundaries, reach, min_strength);
}

EdgeResiduals edge_residuals(const PhotoGradient& g, const Image<float>& boundaries, int reach, double min_strength) {
  return edge_residuals(g, boundaries, {{reach, min_strength}}).front();
}

namespace {

// One reading of the residuals from the boundary pixels (of a map, found with a border of at least reach + 1).
EdgeResiduals residuals_of(const PhotoGradient& g, const std::vector<EdgePixel>& all_edges, const Image<float>& soft,
                           int reach, double min_strength) {
  const int w = soft.width, h = soft.height, border = reach + 1;
  std::vector<EdgePixel> edges;  // those boundary_pixels(boundaries, reach + 1) gives
  for (const auto& e : all_edges)
    if (e.x >= border + 1 && e.x + border + 1 < w && e.y >= border + 1 && e.y + border + 1 < h) edges.push_back(e);
  EdgeResiduals out;
  out.edge_pixels = edges.size();
  std::vector<double> offsets;
  for (const auto& e : edges) {
    // Response across the boundary at quarter-pixel steps along its normal.
    const int steps = 4 * reach;
    std::vector<double> response(std::size_t(2 * steps + 1));
    for (int k = -steps; k <= steps; ++k) {
      const double t = k / 4.0, x = e.x + t * e.nx, y = e.y + t * e.ny;
      response[std::size_t(k + steps)] = std::abs(bilinear(g.gx, x, y) * e.nx + bilinear(g.gy, x, y) * e.ny) / g.unit;
    }
    const auto best = std::size_t(std::max_element(response.begin(), response.end()) - response.begin());
    // A peak at the end of the reach is no peak, and a weak one is texture.
    if (best == 0 || best + 1 == response.size() || response[best] < min_strength) continue;
    const double t = (double(best) - steps + parabola_peak(response[best - 1], response[best], response[best + 1])) / 4.0;
    std::array<double, 9> line{};
    for (int k = -4; k <= 4; ++k) line[std::size_t(k + 4)] = bilinear(soft, e.x + 0.25 * k * e.nx, e.y + 0.25 * k * e.ny);
    const auto top = std::size_t(std::max_element(line.begin(), line.end()) - line.begin());
    double model_t = (double(top) - 4) / 4.0;
    if (top > 0 && top + 1 < line.size()) model_t += parabola_peak(line[top - 1], line[top], line[top + 1]) / 4.0;
    offsets.push_back(std::abs(t - model_t));
  }
  out.with_peak = offsets.size();
  if (!offsets.empty()) {
    std::size_t within = 0;
    for (const double o : offsets) within += o <= 1;
    out.within_1px = double(within) / double(offsets.size());
    auto mid = offsets.begin() + std::ptrdiff_t(offsets.size() / 2);
    std::nth_element(offsets.begin(), mid, offsets.end());
    out.median_abs_px = *mid;
  }
  return out;
}

}  // namespace

std::vector<EdgeResiduals> edge_residuals(const PhotoGradient& g, const Image<float>& boundaries,
                                          const std::vector<std::pair<int, double>>& readings) {
  if (g.gx.width != boundaries.width || g.gx.height != boundaries.height)
    throw Error("edge residuals: the photo and the model's boundary map differ in size");
  if (readings.empty()) return {};
  int reach = readings.front().first;
  for (const auto& r : readings) reach = std::min(reach, r.first);
  const auto edges = boundary_pixels(boundaries, reach + 1);  // the widest set: each reading keeps its own
  // Boundary pixels come in pairs either side of the model's edge: measure from the edge itself, the peak of
  // the blurred boundary map across the pair.
  const Image<float> soft = blur(boundaries, 1);
  std::vector<EdgeResiduals> out;
  for (const auto& [r, strength] : readings) out.push_back(residuals_of(g, edges, soft, r, strength));
  return out;
}

EdgeAlignment align_edges(const Image<float>& photo, const Image<float>& boundaries, int radius) {
  if (photo.width != boundaries.width || photo.height != boundaries.height)
    throw Error("edge alignment: the photo and the model's boundary map differ in size");
  return align_edges(photo_gradient(photo), boundaries, radius);
}

EdgeAlignment align_edges(const PhotoGradient& g, const Image<float>& boundaries, int radius) {
  if (g.gx.width != boundaries.width || g.gx.height != boundaries.height)
    throw Error("edge alignment: the photo and the model's boundary map differ in size");
  EdgeAlignment result;
  result.search_radius = radius;

  const std::vector<EdgePixel> edges = boundary_pixels(boundaries, radius);
  result.edge_pixels = edges.size();
  if (edges.size() < 20) throw Error("edge alignment: the model shows only " + std::to_string(edges.size()) +
                                     " boundary pixels in this view; nothing to register");

  const auto& gx = g.gx;
  const auto& gy = g.gy;
  const double unit = g.unit, saturation = g.saturation;

  const int side = 2 * radius + 1;
  std::vector<double> grid(std::size_t(side) * side, 0), spread(grid.size(), 0);
  tbb::parallel_for(0, side * side, [&](int cell) {
    const int dx = cell % side - radius, dy = cell / side - radius;
    double sum = 0, sum2 = 0;
    for (const auto& e : edges) {
      // Saturated, so that a few very strong edges of things the model lacks (roads, walls, shadows) cannot
      // outvote the model's outline: each boundary pixel counts as met or not, about.
      const double r = std::min(std::abs(gx.at(e.x + dx, e.y + dy) * e.nx + gy.at(e.x + dx, e.y + dy) * e.ny) / unit, saturation);
      sum += r;
      sum2 += r * r;
    }
    const double n = double(edges.size());
    grid[std::size_t(cell)] = sum / n;
    spread[std::size_t(cell)] = std::sqrt(std::max(sum2 / n - (sum / n) * (sum / n), 0.0));
  });
  // Edges blurred wider than the saturation give plateaus: smooth the score surface ([1 2 1]² twice) so that the
  // peak is the plateau's centre, not one of its corners.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> smooth(grid.size(), 0);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        double sum = 0, weight = 0;
        for (int j = -1; j <= 1; ++j)
          for (int i = -1; i <= 1; ++i) {
            const int xx = x + i, yy = y + j;
            if (xx < 0 || yy < 0 || xx >= side || yy >= side) continue;
            const double k = (2 - std::abs(i)) * (2 - std::abs(j));
            sum += k * grid[std::size_t(yy * side + xx)];
            weight += k;
          }
        smooth[std::size_t(y * side + x)] = sum / weight;
      }
    grid.swap(smooth);
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    if (grid[i] > grid[best]) best = i;
  const int bx = int(best % side), by = int(best / side);
  result.best_score = grid[best];
  result.score_at_zero = grid[std::size_t(radius) * side + radius];
  double rival = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const int x = int(i % side), y = int(i / side);
    if (std::max(std::abs(x - bx), std::abs(y - by)) > 3) rival = std::max(rival, grid[i]);
  }
  result.peak_ratio = rival > 0 ? result.best_score / rival : 0;
  result.best_dx = bx - radius;
  result.best_dy = by - radius;
  // Standard error of the mean response per unit of curvature: sigma² ≈ var(mean) / |d²score/ds²|².
  const double standard_error = spread[best] / std::sqrt(double(edges.size()));
  // A peak on the window's edge, or without curvature, says only that the shift lies there or beyond: its
  // sigma is the window's radius (not 0, which would read as certain).
  result.sigma_dx = result.sigma_dy = radius;
  if (bx > 0 && bx < side - 1) {
    result.best_dx += parabola_peak(grid[best - 1], grid[best], grid[best + 1]);
    const double curvature = -(grid[best - 1] - 2 * grid[best] + grid[best + 1]);
    if (curvature > 0) result.sigma_dx = std::min(std::sqrt(2 * standard_error / curvature), double(radius));
  }
  if (by > 0 && by < side - 1) {
    result.best_dy += parabola_peak(grid[best - side], grid[best], grid[best + side]);
    const double curvature = -(grid[best - side] - 2 * grid[best] + grid[best + side]);
    if (curvature > 0) result.sigma_dy = std::min(std::sqrt(2 * standard_error / curvature), double(radius));
  }
  return result;
}

std::optional<std::string> search_edge_warning(double best_dx, double best_dy, int radius) {
  if (std::max(std::abs(best_dx), std::abs(best_dy)) < radius - 0.5) return std::nullopt;
  return "the best shift (" + std::to_string(best_dx) + ", " + std::to_string(best_dy) +
         ") px is at the edge of the search window (--radius " + std::to_string(radius) +
         "): the true shift may lie beyond it";
}

}  // namespace umbra::registration
