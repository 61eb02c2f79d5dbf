#pragma once
// The integer-shift search with sub-pixel refinement that registers one raster against another by normalised
// cross-correlation: render against photo (synth/compare) and model edges against photo gradients
// (register/registration) share it.
#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/image.hpp"
#include "core/statistics.hpp"

namespace umbra {

// Which pixels count at a shift: Overlap takes every pixel whose shifted partner is in the image (so the set
// changes with the shift); Interior takes the pixels at least `radius` from the border, the same set for every
// shift.
enum class ShiftWindow { Overlap, Interior };

struct NccShift {
  int radius = 0;
  double best_dx = 0, best_dy = 0;  // sub-pixel: integer peak plus a parabola through its neighbours, per axis
  double best_score = 0, score_at_zero = 0;
  std::vector<double> grid;  // (2·radius+1)² scores, row dy = -radius first; -2 where fewer than 2 pixels
  double at(int dx, int dy) const { return grid[std::size_t(dy + radius) * (2 * radius + 1) + (dx + radius)]; }
};

// NCC of fixed(x, y) against moving(x + dx, y + dy) over the pixels where use(x, y) is non-zero and both values
// are finite, for every shift up to `radius` in x and y. Correlation of a constant is 0.
template <typename Mask>
NccShift ncc_shift_search(const Image<float>& fixed, const Image<float>& moving, const Image<Mask>& use, int radius,
                          ShiftWindow window) {
  const int w = fixed.width, h = fixed.height, n = 2 * radius + 1;
  NccShift out;
  out.radius = radius;
  out.grid.assign(std::size_t(n) * n, -2);
  // The pixels that count, with their fixed value, listed once in row order: every shift then walks a compact
  // list instead of the whole image and its mask (the sums, and so the scores, are the same to the bit).
  struct Used {
    int x, y;
    float value;
  };
  std::vector<Used> used;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool inside = window == ShiftWindow::Overlap || (x >= radius && x < w - radius && y >= radius && y < h - radius);
      if (inside && use.at(x, y) != Mask{} && std::isfinite(fixed.at(x, y))) used.push_back({x, y, fixed.at(x, y)});
    }
  tbb::parallel_for(0, n * n, [&](int k) {
    const int dx = k % n - radius, dy = k / n - radius;
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    std::size_t count = 0;
    for (const Used& u : used) {
      const int xb = u.x + dx, yb = u.y + dy;
      if (xb < 0 || yb < 0 || xb >= w || yb >= h) continue;  // Overlap only: Interior pixels always have a partner
      const double va = u.value, vb = moving.at(xb, yb);
      if (!std::isfinite(vb)) continue;
      sa += va, sb += vb, saa += va * va, sbb += vb * vb, sab += va * vb, ++count;
    }
    if (count < 2) return;
    const double ca = saa - sa * sa / count, cb = sbb - sb * sb / count, cab = sab - sa * sb / count;
    out.grid[std::size_t(k)] = ca > 0 && cb > 0 ? cab / std::sqrt(ca * cb) : 0;
  });
  const int best = int(std::max_element(out.grid.begin(), out.grid.end()) - out.grid.begin());
  const int bx = best % n, by = best / n;
  out.score_at_zero = out.grid[std::size_t(radius) * n + radius];
  out.best_score = out.grid[std::size_t(best)];
  out.best_dx = bx - radius;
  out.best_dy = by - radius;
  if (bx > 0 && bx + 1 < n) out.best_dx += parabola_peak(out.grid[best - 1], out.grid[best], out.grid[best + 1]);
  if (by > 0 && by + 1 < n) out.best_dy += parabola_peak(out.grid[best - n], out.grid[best], out.grid[best + n]);
  return out;
}

}  // namespace umbra
