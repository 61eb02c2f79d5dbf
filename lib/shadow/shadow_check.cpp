#include "shadow/shadow_check.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace umbra::shadow {

double otsu_threshold(const std::vector<float>& values) {
  float lo = INFINITY, hi = -INFINITY;
  for (const float v : values)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(hi > lo)) throw Error("shadow check: the image window is flat, no threshold");
  constexpr int kBins = 256;
  std::vector<double> histogram(kBins, 0);
  double total = 0;
  for (const float v : values)
    if (std::isfinite(v)) {
      histogram[std::size_t(std::min(kBins - 1, int((v - lo) / (hi - lo) * kBins)))] += 1;
      total += 1;
    }
  double sum_all = 0;
  for (int i = 0; i < kBins; ++i) sum_all += i * histogram[std::size_t(i)];
  double weight_below = 0, sum_below = 0, best = -1;
  int best_bin = 0;
  for (int i = 0; i < kBins - 1; ++i) {
    weight_below += histogram[std::size_t(i)];
    sum_below += i * histogram[std::size_t(i)];
    const double weight_above = total - weight_below;
    if (weight_below == 0 || weight_above == 0) continue;
    const double mean_below = sum_below / weight_below, mean_above = (sum_all - sum_below) / weight_above;
    const double between = weight_below * weight_above * (mean_below - mean_above) * (mean_below - mean_above);
    if (between > best) {
      best = between;
      best_bin = i;
    }
  }
  return lo + (best_bin + 1) * (hi - lo) / kBins;
}

ShadowAgreement compare_cast_shadow(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                    const ShadowBuffer& shadow, std::uint32_t object, double margin) {
  const int w = image.width, h = image.height;
  const auto& ids = shadow.ids;
  if (ids.width != w || ids.height != h || shadow.mask.width != w) throw Error("shadow check: sizes differ");
  auto on_object = [&](int x, int y) {
    const auto id = ids.at(x, y);
    return id != 0 && mesh.object_ids[id - 1] == object;
  };
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (on_object(x, y) && shadow.mask.at(x, y) == kCast) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) throw Error("shadow check: the model casts no shadow on that object in this view");
  const int mx = int(margin * (x1 - x0 + 1)), my = int(margin * (y1 - y0 + 1));
  ShadowAgreement out;
  out.window[0] = std::max(0, x0 - mx);
  out.window[1] = std::max(0, y0 - my);
  out.window[2] = std::min(w, x1 + 1 + mx);
  out.window[3] = std::min(h, y1 + 1 + my);
  std::vector<float> values;
  for (int y = out.window[1]; y < out.window[3]; ++y)
    for (int x = out.window[0]; x < out.window[2]; ++x)
      if (on_object(x, y)) values.push_back(image.at(x, y));
  out.threshold = otsu_threshold(values);
  for (int y = out.window[1]; y < out.window[3]; ++y)
    for (int x = out.window[0]; x < out.window[2]; ++x) {
      if (!on_object(x, y)) continue;
      const bool predicted = shadow.mask.at(x, y) == kCast, dark = image.at(x, y) < out.threshold;
      out.predicted += predicted;
      out.dark += dark;
      out.both += predicted && dark;
    }
  const double union_size = double(out.predicted + out.dark - out.both);
  out.iou = union_size > 0 ? double(out.both) / union_size : 0;
  return out;
}

}  // namespace umbra::shadow
