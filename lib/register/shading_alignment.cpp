#include "register/shading_alignment.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "register/edges.hpp"

namespace umbra::registration {

namespace {

constexpr int kReach = 2;            // the blur's half-width: pixels this close to no model are left out
constexpr int kLargestFineRadius = 10;  // wider windows are searched on a coarser pyramid level first
// The search's smoothings (box half-widths; sigma about 0, 1.4, 2.4, 4.5 and 8.5 px): a DSM's noise is at its
// cells' scale, which may be many pixels, and the photo's detail finer than the model resolves is no evidence.
constexpr int kSmoothings[] = {0, 1, 2, 4, 8};

// Pixels within `reach` (a square) of a set pixel.
Image<std::uint8_t> dilated(const Image<std::uint8_t>& set, int reach) {
  const int w = set.width, h = set.height;
  Image<std::uint8_t> rows(w, h, 1, 0), out(w, h, 1, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (set.at(x, y))
        for (int i = std::max(0, x - reach); i <= std::min(w - 1, x + reach); ++i) rows.at(i, y) = 1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (rows.at(x, y))
        for (int j = std::max(0, y - reach); j <= std::min(h - 1, y + reach); ++j) out.at(x, j) = 1;
  return out;
}

// Three passes of a (2 r + 1)-wide box along rows and columns (borders clamped): about a Gaussian of
// sigma sqrt(r (r + 1)).
Image<float> box_smoothed(Image<float> im, int r) {
  if (r <= 0) return im;
  const int w = im.width, h = im.height;
  std::vector<double> line;
  for (int pass = 0; pass < 3; ++pass) {
    for (int axis = 0; axis < 2; ++axis) {
      const int n = axis == 0 ? w : h, lines = axis == 0 ? h : w;
      line.resize(std::size_t(n));
      for (int l = 0; l < lines; ++l) {
        auto at = [&](int k) -> float& { return axis == 0 ? im.at(k, l) : im.at(l, k); };
        for (int k = 0; k < n; ++k) line[std::size_t(k)] = at(k);
        double sum = 0;
        for (int k = -r; k <= r; ++k) sum += line[std::size_t(std::clamp(k, 0, n - 1))];
        for (int k = 0; k < n; ++k) {
          at(k) = float(sum / (2 * r + 1));
          sum += line[std::size_t(std::clamp(k + r + 1, 0, n - 1))] - line[std::size_t(std::clamp(k - r, 0, n - 1))];
        }
      }
    }
  }
  return im;
}

// One pyramid level: the photo's and the prediction's gradients after a blur as a sensor's point spread would
// make it (and the search's smoothing), which prediction pixels may be compared, and the side of the blocks
// taken as independent (wider than the smoothing ties pixels together).
struct Level {
  Image<float> photo, prediction;
  Image<std::uint8_t> usable;
  Image<float> px, py, sx, sy;  // central differences of the two
  int block = 16;
};

void differentiate(Level& level) {
  auto gradient = [](const Image<float>& im, Image<float>& gx, Image<float>& gy) {
    const int w = im.width, h = im.height;
    gx = Image<float>(w, h, 1, 0.f);
    gy = Image<float>(w, h, 1, 0.f);
    for (int y = 1; y + 1 < h; ++y)
      for (int x = 1; x + 1 < w; ++x) {
        gx.at(x, y) = 0.5f * (im.at(x + 1, y) - im.at(x - 1, y));
        gy.at(x, y) = 0.5f * (im.at(x, y + 1) - im.at(x, y - 1));
      }
  };
  gradient(level.photo, level.px, level.py);
  gradient(level.prediction, level.sx, level.sy);
}

Level level_of(const Image<float>& photo, const Image<float>& prediction, const Image<std::uint8_t>* left_out,
               int smoothing) {
  const int w = prediction.width, h = prediction.height;
  Image<std::uint8_t> excluded(w, h, 1, 0);
  Image<float> filled = prediction;
  for (std::size_t i = 0; i < filled.pixels.size(); ++i)
    if (!std::isfinite(filled.pixels[i]) || (left_out && left_out->pixels[i])) {
      excluded.pixels[i] = 1;
      if (!std::isfinite(filled.pixels[i])) filled.pixels[i] = 0;
    }
  Level level{box_smoothed(blur(photo, 1), smoothing), box_smoothed(blur(filled, 1), smoothing),
              dilated(excluded, kReach + 3 * smoothing), {}, {}, {}, {}, 16 + 6 * smoothing};
  for (auto& u : level.usable.pixels) u = !u;
  differentiate(level);
  return level;
}

// 2 x 2 means; a coarse pixel is usable where its four are.
Level coarser(const Level& fine) {
  const int w = fine.photo.width / 2, h = fine.photo.height / 2;
  Level out{Image<float>(w, h, 1, 0.f), Image<float>(w, h, 1, 0.f), Image<std::uint8_t>(w, h, 1, 0), {}, {}, {}, {},
            std::max(16, fine.block / 2)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float p = 0, s = 0;
      bool usable = true;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          p += fine.photo.at(2 * x + i, 2 * y + j);
          s += fine.prediction.at(2 * x + i, 2 * y + j);
          usable = usable && fine.usable.at(2 * x + i, 2 * y + j);
        }
      out.photo.at(x, y) = 0.25f * p;
      out.prediction.at(x, y) = 0.25f * s;
      out.usable.at(x, y) = usable;
    }
  differentiate(out);
  return out;
}

// The prediction's usable pixels at least `margin` from the image's border (so that every shift within it
// reads the photo inside), with their gradient and their 16 x 16 block.
struct Samples {
  std::vector<int> x, y, block;
  std::vector<float> sx, sy;
  double energy = 0;  // Σ |∇s|²
  int blocks = 0;
};
Samples samples_of(const Level& level, int margin) {
  Samples s;
  const int w = level.photo.width, h = level.photo.height, block = level.block, across = (w + block - 1) / block;
  for (int y = margin; y < h - margin; ++y)
    for (int x = margin; x < w - margin; ++x)
      if (level.usable.at(x, y)) {
        s.x.push_back(x);
        s.y.push_back(y);
        s.block.push_back((y / block) * across + x / block);
        s.sx.push_back(level.sx.at(x, y));
        s.sy.push_back(level.sy.at(x, y));
        s.energy += double(s.sx.back()) * s.sx.back() + double(s.sy.back()) * s.sy.back();
      }
  s.blocks = across * ((h + block - 1) / block);
  return s;
}

// Σ ∇s·∇p(x + d) / sqrt(Σ|∇s|² Σ|∇p(x + d)|²).
double score_at(const Level& level, const Samples& s, int dx, int dy) {
  double sp = 0, pp = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const int x = s.x[i] + dx, y = s.y[i] + dy;
    const double gx = level.px.at(x, y), gy = level.py.at(x, y);
    sp += s.sx[i] * gx + s.sy[i] * gy;
    pp += gx * gx + gy * gy;
  }
  return pp > 0 && s.energy > 0 ? sp / std::sqrt(s.energy * pp) : 0;
}

// Per block, Σ over its pixels of Σ_k weight_k · ∇s·∇p(x + d_k): a linear combination of the scores' numerators
// at a few shifts, for the block standard errors.
std::vector<double> block_sums(const Level& level, const Samples& s, const std::vector<std::array<int, 2>>& shifts,
                               const std::vector<double>& weights) {
  std::vector<double> out(std::size_t(s.blocks), 0);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    double v = 0;
    for (std::size_t k = 0; k < shifts.size(); ++k) {
      const int x = s.x[i] + shifts[k][0], y = s.y[i] + shifts[k][1];
      v += weights[k] * (s.sx[i] * level.px.at(x, y) + s.sy[i] * level.py.at(x, y));
    }
    out[std::size_t(s.block[i])] += v;
  }
  return out;
}

// The total of independent block sums and its standard error.
std::pair<double, double> total_and_error(const std::vector<double>& blocks) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const double b : blocks)
    if (b != 0) {
      sum += b;
      sum2 += b * b;
      ++n;
    }
  if (n < 2) return {sum, INFINITY};
  const double mean = sum / n, variance = std::max(sum2 / n - mean * mean, 0.0) * n / (n - 1);
  return {sum, std::sqrt(n * variance)};
}

// The score at every shift of a (2 r + 1)² window centred on `centre`.
std::vector<double> surface_around(const Level& level, const Samples& s, int cx, int cy, int r) {
  const int side = 2 * r + 1;
  std::vector<double> out(std::size_t(side) * std::size_t(side));
  tbb::parallel_for(0, side * side, [&](int cell) {
    out[std::size_t(cell)] = score_at(level, s, cx + cell % side - r, cy + cell / side - r);
  });
  return out;
}

Samples checked_samples(const Level& level, int margin) {
  Samples s = samples_of(level, margin);
  if (s.x.size() < 100 || !(s.energy > 0))
    throw Error("shading alignment: only " + std::to_string(s.x.size()) +
                " pixels of predicted shading (or no shading contrast) to compare with the photo; nothing to register");
  return s;
}

}  // namespace

namespace {

// The rival of the peak at (bx, by) on a (2 r + 1)² surface: the best other local maximum at least `apart`
// cells from it, a second candidate the photo might be matching, or where the surface has none, the best shift
// on the window's edge. A peak's own shoulder is no rival: its breadth is the sigma's business. -1: none.
int rival_of(const std::vector<double>& whole, int r, int bx, int by, int apart) {
  const int side = 2 * r + 1;
  auto value = [&](int x, int y) { return whole[std::size_t((y + r) * side + x + r)]; };
  int rival = -1;
  auto consider = [&](int cell) {
    if (rival < 0 || whole[std::size_t(cell)] > whole[std::size_t(rival)]) rival = cell;
  };
  for (int cell = 0; cell < side * side; ++cell) {
    const int x = cell % side - r, y = cell / side - r;
    if (std::max(std::abs(x - bx), std::abs(y - by)) < apart || std::max(std::abs(x), std::abs(y)) == r) continue;
    bool local_max = true;
    for (int j = -1; j <= 1 && local_max; ++j)
      for (int i = -1; i <= 1; ++i)
        if ((i || j) && value(x + i, y + j) > value(x, y)) {
          local_max = false;
          break;
        }
    if (local_max) consider(cell);
  }
  if (rival >= 0) return rival;
  for (int cell = 0; cell < side * side; ++cell) {
    const int x = cell % side - r, y = cell / side - r;
    if (std::max(std::abs(x), std::abs(y)) == r && std::max(std::abs(x - bx), std::abs(y - by)) >= apart) consider(cell);
  }
  return rival;
}

ShadingAlignment align_at(const Image<float>& photo, const Image<float>& prediction, int radius,
                          const Image<std::uint8_t>* left_out, int smoothing) {
  std::vector<Level> levels{level_of(photo, prediction, left_out, smoothing)};
  while ((radius >> (levels.size() - 1)) > kLargestFineRadius && levels.back().photo.width >= 128 &&
         levels.back().photo.height >= 128)
    levels.push_back(coarser(levels.back()));
  ShadingAlignment out;
  out.levels = int(levels.size());
  out.smoothing = smoothing;

  // The coarsest level: the whole window, and the rival peak (at least 3 px away at full resolution).
  const int top = int(levels.size()) - 1;
  const int coarse_r = (radius + (1 << top) - 1) >> top;
  const Level& coarsest = levels[std::size_t(top)];
  const Samples coarse = checked_samples(coarsest, coarse_r + 1);
  const std::vector<double> whole = surface_around(coarsest, coarse, 0, 0, coarse_r);
  const int side = 2 * coarse_r + 1;
  const auto best_cell = int(std::max_element(whole.begin(), whole.end()) - whole.begin());
  int bx = best_cell % side - coarse_r, by = best_cell / side - coarse_r;
  const int apart = std::max(1, (3 + (1 << top) - 1) >> top);
  const int rival_cell = rival_of(whole, coarse_r, bx, by, apart);

  // Finer levels: ±2 around the doubled estimate, within the window.
  for (int l = top - 1; l >= 0; --l) {
    const int r_l = (radius + (1 << l) - 1) >> l;
    const Level& level = levels[std::size_t(l)];
    const int cx = std::clamp(2 * bx, -r_l + 2, r_l - 2), cy = std::clamp(2 * by, -r_l + 2, r_l - 2);
    const auto local = surface_around(level, checked_samples(level, r_l + 1), cx, cy, 2);
    const auto cell = int(std::max_element(local.begin(), local.end()) - local.begin());
    bx = std::clamp(cx + cell % 5 - 2, -r_l, r_l);
    by = std::clamp(cy + cell / 5 - 2, -r_l, r_l);
  }

  const Level& fine = levels[0];
  const Samples full = top == 0 ? coarse : checked_samples(fine, radius + 1);  // one level: the same samples
  out.pixels = full.x.size();
  out.best_score = score_at(fine, full, bx, by);
  out.score_at_zero = score_at(fine, full, 0, 0);
  if (rival_cell >= 0) {
    const int rx = std::clamp((rival_cell % side - coarse_r) << top, -radius, radius);
    const int ry = std::clamp((rival_cell / side - coarse_r) << top, -radius, radius);
    const double rival = score_at(fine, full, rx, ry);
    out.peak_ratio = rival > 0 ? out.best_score / rival : 0;
    const auto [difference, error] = total_and_error(block_sums(fine, full, {{bx, by}, {rx, ry}}, {1, -1}));
    out.peak_z = error > 0 ? difference / error : 0;
  }
  // Per axis: the parabola through the peak and its neighbours, its offset's error from the block spread of
  // the slope (the curvature's own spread is second order).
  auto axis = [&](int at, int ax, int ay, double& best, double& sigma) {
    best = at;
    sigma = radius;
    if (std::abs(at) >= radius) {
      out.at_window_edge = true;
      return;
    }
    const double minus = score_at(fine, full, bx - ax, by - ay), plus = score_at(fine, full, bx + ax, by + ay);
    const double curvature = -(minus - 2 * out.best_score + plus);
    if (!(curvature > 0)) return;
    best += parabola_peak(minus, out.best_score, plus);
    const auto [slope, slope_error] = total_and_error(block_sums(fine, full, {{bx + ax, by + ay}, {bx - ax, by - ay}}, {0.5, -0.5}));
    const auto [bend, bend_error] = total_and_error(block_sums(fine, full, {{bx + ax, by + ay}, {bx, by}, {bx - ax, by - ay}}, {-1, 2, -1}));
    (void)slope;
    (void)bend_error;
    if (bend > 0) sigma = std::min(slope_error / bend, double(radius));
  };
  axis(bx, 1, 0, out.best_dx, out.sigma_dx);
  axis(by, 0, 1, out.best_dy, out.sigma_dy);
  return out;
}

}  // namespace

ShadingAlignment align_shading(const Image<float>& photo, const Image<float>& prediction, int radius,
                               const Image<std::uint8_t>* left_out, std::optional<int> smoothing) {
  if (photo.width != prediction.width || photo.height != prediction.height)
    throw Error("shading alignment: the photo and the prediction differ in size");
  if (left_out && (left_out->width != photo.width || left_out->height != photo.height))
    throw Error("shading alignment: the left-out mask and the photo differ in size");
  if (radius < 1) throw Error("shading alignment: the search radius must be at least 1 px");
  if (smoothing) return align_at(photo, prediction, radius, left_out, *smoothing);
  std::optional<ShadingAlignment> best;
  for (const int r : kSmoothings) {
    if (best && 6 * r + 2 * radius > std::min(photo.width, photo.height) / 2) break;  // too little image left
    ShadingAlignment a = align_at(photo, prediction, radius, left_out, r);
    if (best && !(a.peak_z > best->peak_z)) break;  // past the scale the evidence peaks at
    best = a;
  }
  return *best;
}

double shading_match(const Image<float>& photo, const Image<float>& prediction, const Image<std::uint8_t>* left_out,
                     int smoothing) {
  if (photo.width != prediction.width || photo.height != prediction.height)
    throw Error("shading match: the photo and the prediction differ in size");
  const Level level = level_of(photo, prediction, left_out, smoothing);
  return score_at(level, checked_samples(level, 1), 0, 0);
}

}  // namespace umbra::registration
