#include "synth/compare.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/statistics.hpp"

namespace umbra::synth {

Agreement compare_images(const io::Image<float>& a, const io::Image<float>& b, const io::Image<std::uint8_t>& use) {
  if (a.width != b.width || a.height != b.height || a.width != use.width || a.height != use.height)
    throw Error("compare: images of different sizes (" + std::to_string(a.width) + "x" + std::to_string(a.height) +
                " and " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
  if (a.channels != b.channels)
    throw Error("compare: " + std::to_string(a.channels) + " channels against " + std::to_string(b.channels));
  const auto ga = io::to_gray(a), gb = io::to_gray(b);
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, se = 0, peak = 1;
  std::size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (!use.at(x, y)) continue;
      const double va = ga.at(x, y), vb = gb.at(x, y);
      if (!std::isfinite(va) || !std::isfinite(vb)) continue;
      bool finite = true;
      double e = 0;
      for (int c = 0; c < a.channels; ++c) {
        const double d = double(a.at(x, y, c)) - b.at(x, y, c);
        finite = finite && std::isfinite(d);
        e += d * d;
      }
      if (!finite) continue;
      for (int c = 0; c < a.channels; ++c) peak = std::max(peak, double(b.at(x, y, c)));
      ++n;
      sa += va, sb += vb, saa += va * va, sbb += vb * vb, sab += va * vb, se += e;
    }
  if (n < 2) throw Error("compare: fewer than 2 pixels to compare");
  Agreement out;
  out.pixels = n;
  const double ca = saa - sa * sa / n, cb = sbb - sb * sb / n, cab = sab - sa * sb / n;
  out.ncc = ca > 0 && cb > 0 ? cab / std::sqrt(ca * cb) : 0;
  out.rmse = std::sqrt(se / (double(n) * a.channels));
  out.peak = peak;
  out.psnr_db = out.rmse > 0 ? 20 * std::log10(peak / out.rmse) : INFINITY;
  return out;
}

ShiftSearch best_shift(const io::Image<float>& rendered, const io::Image<float>& real, const io::Image<std::uint8_t>& use,
                       int radius) {
  if (rendered.width != real.width || rendered.height != real.height)
    throw Error("shift search: images of different sizes");
  const auto a = io::to_gray(rendered), b = io::to_gray(real);
  const int w = a.width, h = a.height, n = 2 * radius + 1;
  std::vector<double> ncc(std::size_t(n) * n, -2);
  tbb::parallel_for(0, n * n, [&](int k) {
    const int dx = k % n - radius, dy = k / n - radius;
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    std::size_t count = 0;
    for (int y = std::max(0, -dy); y < std::min(h, h - dy); ++y)
      for (int x = std::max(0, -dx); x < std::min(w, w - dx); ++x) {
        if (!use.at(x, y)) continue;
        const double va = a.at(x, y), vb = b.at(x + dx, y + dy);
        if (!std::isfinite(va) || !std::isfinite(vb)) continue;
        sa += va, sb += vb, saa += va * va, sbb += vb * vb, sab += va * vb, ++count;
      }
    if (count < 2) return;
    const double ca = saa - sa * sa / count, cb = sbb - sb * sb / count, cab = sab - sa * sb / count;
    ncc[std::size_t(k)] = ca > 0 && cb > 0 ? cab / std::sqrt(ca * cb) : 0;
  });
  const int best = int(std::max_element(ncc.begin(), ncc.end()) - ncc.begin());
  const int bx = best % n, by = best / n;
  ShiftSearch out;
  out.radius = radius;
  out.ncc_at_zero = ncc[std::size_t(radius) * n + radius];
  out.ncc_at_best = ncc[std::size_t(best)];
  out.best_dx = bx - radius;
  out.best_dy = by - radius;
  if (bx > 0 && bx + 1 < n) out.best_dx += parabola_peak(ncc[by * n + bx - 1], ncc[by * n + bx], ncc[by * n + bx + 1]);
  if (by > 0 && by + 1 < n) out.best_dy += parabola_peak(ncc[(by - 1) * n + bx], ncc[by * n + bx], ncc[(by + 1) * n + bx]);
  return out;
}

}  // namespace umbra::synth
