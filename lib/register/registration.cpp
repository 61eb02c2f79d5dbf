#include "core/statistics.hpp"
#include "register/registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <array>
#include <cmath>

#include "core/error.hpp"

namespace umbra::registration {

namespace {

struct Sums {
  double n = 0, a = 0, b = 0, aa = 0, bb = 0, ab = 0;
  Sums& operator+=(const Sums& o) {
    n += o.n; a += o.a; b += o.b; aa += o.aa; bb += o.bb; ab += o.ab;
    return *this;
  }
  double correlation() const {
    const double va = aa - a * a / n, vb = bb - b * b / n;
    if (!(n > 1) || !(va > 0) || !(vb > 0)) return 0;
    return (ab - a * b / n) / std::sqrt(va * vb);
  }
};

}  // namespace

RegistrationResult register_edges(const io::Image<float>& photo, const io::Image<float>& model,
                                  const io::Image<float>& mask, int radius) {
  if (photo.width != model.width || photo.height != model.height || mask.width != model.width ||
      mask.height != model.height)
    throw Error("registration: the photo (" + std::to_string(photo.width) + "x" + std::to_string(photo.height) +
                ") and the camera (" + std::to_string(model.width) + "x" + std::to_string(model.height) +
                ") differ in size");
  const int w = model.width, h = model.height;
  RegistrationResult result;
  result.search_radius = radius;
  const int side = 2 * radius + 1;
  std::vector<double> grid(std::size_t(side) * side, 0);
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const Sums s = tbb::parallel_reduce(
          tbb::blocked_range<int>(radius, h - radius), Sums{},
          [&](const tbb::blocked_range<int>& rows, Sums acc) {
            for (int y = rows.begin(); y != rows.end(); ++y)
              for (int x = radius; x < w - radius; ++x) {
                if (mask.at(x, y) == 0) continue;
                const double a = photo.at(x + dx, y + dy), b = model.at(x, y);
                acc.n += 1; acc.a += a; acc.b += b; acc.aa += a * a; acc.bb += b * b; acc.ab += a * b;
              }
            return acc;
          },
          [](Sums x, const Sums& y) { return x += y; });
      const double c = s.correlation();
      grid[std::size_t(dy + radius) * side + (dx + radius)] = c;
      result.scores.push_back({dx, dy, c});
      if (dx == 0 && dy == 0) result.score_at_zero = c;
    }
  std::size_t best = 0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    if (grid[i] > grid[best]) best = i;
  const int bx = int(best % side), by = int(best / side);
  result.best_score = grid[best];
  result.best_dx = bx - radius;
  result.best_dy = by - radius;
  if (bx > 0 && bx < side - 1)
    result.best_dx += parabola_peak(grid[best - 1], grid[best], grid[best + 1]);
  if (by > 0 && by < side - 1)
    result.best_dy += parabola_peak(grid[best - side], grid[best], grid[best + side]);
  return result;
}

io::Image<std::uint8_t> overlay(const io::Image<std::uint8_t>& photo, const io::Image<float>& boundaries) {
  if (photo.width != boundaries.width || photo.height != boundaries.height)
    throw Error("overlay: the photo and the item buffer differ in size");
  io::Image<std::uint8_t> out(photo.width, photo.height, 3);
  for (int y = 0; y < photo.height; ++y)
    for (int x = 0; x < photo.width; ++x) {
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = photo.at(x, y, photo.channels >= 3 ? c : 0);
      if (boundaries.at(x, y) > 0) {
        out.at(x, y, 0) = 255;
        out.at(x, y, 1) = 230;
        out.at(x, y, 2) = 0;
      }
    }
  return out;
}

}  // namespace umbra::registration
