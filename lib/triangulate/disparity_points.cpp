#include "triangulate/disparity_points.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <cmath>
#include <limits>
#include <algorithm>
#include <utility>

#include "core/error.hpp"
#include "core/statistics.hpp"

namespace umbra::triangulate {

namespace {

struct Meeting {
  Eigen::Vector3d midpoint;
  double miss = 0;  // distance between the rays at closest approach
};

// Closest approach of two rays; nothing when they are nearly parallel or meet behind either origin.
std::optional<Meeting> closest_approach(const sensor::WorldRay& a, const sensor::WorldRay& b) {
  const Eigen::Vector3d w = a.origin - b.origin;
  const double ab = a.direction.dot(b.direction), d = a.direction.dot(w), e = b.direction.dot(w);
  const double denominator = 1 - ab * ab;
  if (denominator < 1e-12) return std::nullopt;  // within 1e-6 rad of parallel: no depth
  const double s = (ab * e - d) / denominator, t = (e - ab * d) / denominator;
  if (s <= 0 || t <= 0) return std::nullopt;
  const Eigen::Vector3d pa = a.origin + s * a.direction, pb = b.origin + t * b.direction;
  return Meeting{0.5 * (pa + pb), (pa - pb).norm()};
}

struct Partial {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> misses;
  std::size_t matches = 0, outside = 0, missed = 0, parallel = 0;
};

void triangulate_row(const Image<float>& disparity, const sensor::Sensor& left, const sensor::Sensor& right,
                     const TriangulationOptions& options, int y, Partial& out) {
  for (int x = 0; x < disparity.width; ++x) {
    const float d = disparity.at(x, y);
    if (!std::isfinite(d)) continue;
    ++out.matches;
    const Eigen::Vector2d pl(x + 0.5, y + 0.5);
    const Eigen::Vector2d pr = options.along_rows ? Eigen::Vector2d(pl.x(), pl.y() - d) : Eigen::Vector2d(pl.x() - d, pl.y());
    if (pr.x() < 0 || pr.y() < 0 || pr.x() > right.width() || pr.y() > right.height()) {
      ++out.outside;
      continue;
    }
    const auto ray_l = left.ray(pl), ray_r = right.ray(pr), ray_next = left.ray(pl + Eigen::Vector2d(1, 0));
    const auto meeting = ray_l && ray_r ? closest_approach(*ray_l, *ray_r) : std::nullopt;
    if (!meeting || !ray_next) {
      ++out.parallel;
      continue;
    }
    // The left pixel's footprint at the point: how far the next pixel's ray passes from it.
    const Eigen::Vector3d to_point = meeting->midpoint - ray_next->origin;
    const double footprint = (to_point - to_point.dot(ray_next->direction) * ray_next->direction).norm();
    const double miss_pixels = footprint > 0 ? meeting->miss / footprint : INFINITY;
    if (!(miss_pixels <= options.max_miss_pixels)) {
      ++out.missed;
      continue;
    }
    out.points.push_back(meeting->midpoint);
    out.misses.push_back(miss_pixels);
  }
}

}  // namespace

Triangulation triangulate_disparity(const Image<float>& disparity, const sensor::Sensor& left,
                                    const sensor::Sensor& right, const TriangulationOptions& options) {
  if (disparity.width != left.width() || disparity.height != left.height() || disparity.channels != 1)
    throw Error("triangulation: the disparity map is " + std::to_string(disparity.width) + " x " +
                std::to_string(disparity.height) + " x " + std::to_string(disparity.channels) + ", the left view " +
                std::to_string(left.width()) + " x " + std::to_string(left.height()) + " x 1");
  const Partial all = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, disparity.height), Partial{},
      [&](const tbb::blocked_range<int>& rows, Partial p) {
        for (int y = rows.begin(); y != rows.end(); ++y) triangulate_row(disparity, left, right, options, y, p);
        return p;
      },
      [](Partial a, const Partial& b) {
        a.points.insert(a.points.end(), b.points.begin(), b.points.end());
        a.misses.insert(a.misses.end(), b.misses.begin(), b.misses.end());
        a.matches += b.matches, a.outside += b.outside, a.missed += b.missed, a.parallel += b.parallel;
        return a;
      });
  Triangulation t;
  t.points = all.points;
  t.matches = all.matches, t.outside = all.outside, t.missed = all.missed, t.parallel = all.parallel;
  t.median_miss_pixels = median(all.misses);
  return t;
}

PointDsm rasterise_points(const std::vector<Eigen::Vector3d>& points, const geo::Frame& frame, const geo::MapGrid& grid) {
  // (cell, height) sorted by cell: the median of each run, without a vector per cell. The map conversions (ENU to
  // geodetic to the grid's CRS) are most of the time: in parallel, each point its own slot.
  constexpr std::size_t kOutside = std::numeric_limits<std::size_t>::max();
  std::vector<std::pair<std::size_t, float>> cell_heights(points.size(), {kOutside, 0.f});
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t k) {
    const geo::Geodetic g = frame.geodetic_from_local(points[k]);
    const Eigen::Vector2d xy = grid.crs.from_geodetic(g);
    const double i = std::floor((xy.x() - grid.x0) / grid.cell), j = std::floor((grid.y0 - xy.y()) / grid.cell);
    if (i < 0 || j < 0 || i >= grid.width || j >= grid.height) return;
    cell_heights[k] = {std::size_t(j) * std::size_t(grid.width) + std::size_t(i), float(g.h_m)};
  });
  cell_heights.erase(std::remove_if(cell_heights.begin(), cell_heights.end(),
                                    [](const auto& c) { return c.first == kOutside; }),
                     cell_heights.end());
  tbb::parallel_sort(cell_heights.begin(), cell_heights.end());
  PointDsm out;
  out.in_grid = cell_heights.size();
  out.dsm = Image<float>(grid.width, grid.height, 1, NAN);
  for (std::size_t begin = 0; begin < cell_heights.size();) {
    std::size_t end = begin;
    while (end < cell_heights.size() && cell_heights[end].first == cell_heights[begin].first) ++end;
    // Runs are sorted by height: the median (the two middle ones' mean in an even run, unbiased on a slope).
    const std::size_t n = end - begin, upper = begin + n / 2;
    out.dsm.pixels[cell_heights[begin].first] =
        n % 2 ? cell_heights[upper].second : 0.5f * (cell_heights[upper - 1].second + cell_heights[upper].second);
    begin = end;
  }
  return out;
}

}  // namespace umbra::triangulate
