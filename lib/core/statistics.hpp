#pragma once
// Robust summaries used by the fits and checks: the median and quantiles of a sample (taken by value, as
// nth_element reorders it), and the sub-pixel peak of a parabola through three samples.
#include <algorithm>
#include <cmath>
#include <vector>

namespace umbra {

// q in [0, 1]; NaN for an empty sample.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const auto at = v.begin() + std::ptrdiff_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The median of the shortest half of the sample (the shorth's half): where the sample is densest, unmoved by up to
// half of it lying anywhere else (pairs of mismatched textures); NaN for an empty sample.
inline double shortest_half_median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2 + 1;
  std::size_t best = 0;
  for (std::size_t i = 0; i + h <= v.size(); ++i)
    if (v[i + h - 1] - v[i] < v[best + h - 1] - v[best]) best = i;
  return v[best + h / 2];
}

// Offset of the vertex of the parabola through (-1, left), (0, centre), (1, right), within [-0.5, 0.5];
// 0 where the samples do not curve down.
inline double parabola_peak(double left, double centre, double right) {
  const double denominator = left - 2 * centre + right;
  if (!(denominator < 0)) return 0;
  return std::clamp(0.5 * (left - right) / denominator, -0.5, 0.5);
}

}  // namespace umbra
