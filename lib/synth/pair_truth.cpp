#include "synth/pair_truth.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

namespace umbra::synth {

PairTruth pair_truth(const raycast::Scene& scene, const sensor::Sensor& a, const sensor::Sensor& b,
                     const Image<float>& range_a, DisparityAxis axis, double relative_tolerance) {
  const int w = range_a.width, h = range_a.height;
  PairTruth out;
  out.position_in_b = Image<double>(w, h, 2, NAN);
  out.disparity = Image<float>(w, h, 1, NAN);
  out.visibility = Image<std::uint8_t>(w, h, 1, kPairNoModel);
  std::atomic<std::size_t> visible{0}, hidden{0}, outside{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    std::size_t v = 0, hd = 0, o = 0;
    for (int y = rows.begin(); y != rows.end(); ++y) {
      // Neighbours project near each other: a sensor that searches (a pushbroom) starts from the last answer.
      std::optional<Eigen::Vector2d> last;
      for (int x = 0; x < w; ++x) {
        const float r = range_a.at(x, y);
        if (!std::isfinite(r)) continue;
        const auto ray = a.ray({x + 0.5, y + 0.5});
        if (!ray) continue;
        const Eigen::Vector3d point = ray->origin + double(r) * ray->direction;
        const auto p = last ? b.project_near(point, *last) : b.project(point);
        last = p;
        if (!p || !(p->x() >= 0 && p->x() < b.width() && p->y() >= 0 && p->y() < b.height())) {
          out.visibility.at(x, y) = kPairOutside;
          ++o;
          continue;
        }
        out.disparity.at(x, y) = float(axis == DisparityAxis::Columns ? x + 0.5 - p->x() : y + 0.5 - p->y());
        const auto back = b.ray(*p);
        const auto hit = back ? scene.intersect(back->origin, back->direction) : std::nullopt;
        const double range_b = back ? (point - back->origin).dot(back->direction) : NAN;
        if (!hit || std::abs(hit->distance - range_b) > relative_tolerance * range_b) {
          out.visibility.at(x, y) = kPairHidden;
          ++hd;
          continue;
        }
        out.visibility.at(x, y) = kPairVisible;
        out.position_in_b.at(x, y, 0) = p->x();
        out.position_in_b.at(x, y, 1) = p->y();
        ++v;
      }
    }
    visible += v, hidden += hd, outside += o;
  });
  out.visible = visible, out.hidden = hidden, out.outside = outside;
  return out;
}

}  // namespace umbra::synth
