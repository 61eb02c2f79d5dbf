#include "synth/compare.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/ncc_shift.hpp"
#include "core/statistics.hpp"
#include "io/image.hpp"

namespace umbra::synth {

DataPeak data_peak(double largest, int container_bits) {
  if (container_bits <= 0) return {std::max(1.0, largest), 0};
  const double full = std::ldexp(1.0, container_bits) - 1;  // the container's largest code
  const double code = std::max(0.0, largest) * full;
  int k = 8;
  while (k < container_bits && std::ldexp(1.0, k) - 1 < code - 1e-6) ++k;
  return {(std::ldexp(1.0, k) - 1) / full, k};
}

Agreement compare_images(const Image<float>& a, const Image<float>& b, const Image<std::uint8_t>& use,
                         int container_bits) {
  if (a.width != b.width || a.height != b.height || a.width != use.width || a.height != use.height)
    throw Error("compare: images of different sizes (" + std::to_string(a.width) + "x" + std::to_string(a.height) +
                " and " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
  if (a.channels != b.channels)
    throw Error("compare: " + std::to_string(a.channels) + " channels against " + std::to_string(b.channels));
  const auto ga = io::to_gray(a), gb = io::to_gray(b);
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, se = 0, largest = 0;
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
      for (int c = 0; c < a.channels; ++c) largest = std::max(largest, double(b.at(x, y, c)));
      ++n;
      sa += va, sb += vb, saa += va * va, sbb += vb * vb, sab += va * vb, se += e;
    }
  if (n < 2) throw Error("compare: fewer than 2 pixels to compare");
  Agreement out;
  out.pixels = n;
  const double ca = saa - sa * sa / n, cb = sbb - sb * sb / n, cab = sab - sa * sb / n;
  out.ncc = ca > 0 && cb > 0 ? cab / std::sqrt(ca * cb) : 0;
  out.rmse = std::sqrt(se / (double(n) * a.channels));
  const DataPeak peak = data_peak(largest, container_bits);
  out.peak = peak.peak;
  out.peak_bits = peak.bits;
  out.psnr_db = out.rmse > 0 ? 20 * std::log10(out.peak / out.rmse) : INFINITY;
  return out;
}

ShiftSearch best_shift(const Image<float>& rendered, const Image<float>& real, const Image<std::uint8_t>& use,
                       int radius) {
  if (rendered.width != real.width || rendered.height != real.height)
    throw Error("shift search: images of different sizes");
  const NccShift search = ncc_shift_search(io::to_gray(rendered), io::to_gray(real), use, radius, ShiftWindow::Overlap);
  ShiftSearch out;
  out.radius = radius;
  out.ncc_at_zero = search.score_at_zero;
  out.ncc_at_best = search.best_score;
  out.best_dx = search.best_dx;
  out.best_dy = search.best_dy;
  return out;
}

}  // namespace umbra::synth
