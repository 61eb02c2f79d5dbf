#include "ortho/ortho.hpp"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace umbra::ortho {

namespace {

float bilinear(const Image<float>& im, const Eigen::Vector2d& pixel) {
  // Pixel centres at +0.5 (umbra's convention).
  const double x = pixel.x() - 0.5, y = pixel.y() - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= im.width || y0 + 1 >= im.height) return NAN;
  const double fx = x - x0, fy = y - y0;
  return float((1 - fy) * ((1 - fx) * im.at(x0, y0) + fx * im.at(x0 + 1, y0)) +
               fy * ((1 - fx) * im.at(x0, y0 + 1) + fx * im.at(x0 + 1, y0 + 1)));
}

}  // namespace

geo::MapGrid grid_over(const mesh::TriangleMesh& mesh, const geo::Frame& frame, const geo::Crs& crs, double cell) {
  if (!(cell > 0)) throw Error("ortho grid: the cell size must be positive");
  const auto [lo, hi] = mesh.bounds();
  Eigen::Vector2d min(INFINITY, INFINITY), max(-INFINITY, -INFINITY);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    const Eigen::Vector2d xy = crs.from_geodetic(frame.geodetic_from_local(corner));
    min = min.cwiseMin(xy);
    max = max.cwiseMax(xy);
  }
  geo::MapGrid grid;
  grid.crs = crs;
  grid.cell = cell;
  grid.x0 = std::floor(min.x() / cell) * cell;
  grid.y0 = std::ceil(max.y() / cell) * cell;
  grid.width = int(std::ceil((max.x() - grid.x0) / cell));
  grid.height = int(std::ceil((grid.y0 - min.y()) / cell));
  if (grid.width <= 0 || grid.height <= 0 || double(grid.width) * grid.height > 4e8)
    throw Error("ortho grid: " + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                " cells; choose a larger cell size");
  return grid;
}

geo::MapGrid grid_from_bounds(const geo::Crs& crs, const std::array<double, 4>& bounds, double cell) {
  const auto [xmin, ymin, xmax, ymax] = bounds;
  if (!(cell > 0) || !std::isfinite(cell)) throw Error("ortho grid: the cell size must be positive");
  if (!(xmax > xmin) || !(ymax > ymin) || !std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin))
    throw Error("ortho grid: bounds must be xmin ymin xmax ymax with xmin < xmax and ymin < ymax");
  geo::MapGrid grid;
  grid.crs = crs;
  grid.cell = cell;
  grid.x0 = xmin;
  grid.y0 = ymax;
  // Whole cells; a remainder below a millionth of a cell is rounding, not another column.
  grid.width = int(std::ceil((xmax - xmin) / cell - 1e-6));
  grid.height = int(std::ceil((ymax - ymin) / cell - 1e-6));
  if (double(grid.width) * grid.height > 4e8)
    throw Error("ortho grid: " + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                " cells; choose a larger cell size");
  return grid;
}

Products render_products(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const geo::Frame& frame,
                         const geo::MapGrid& grid, const std::optional<Source>& source) {
  const auto start = std::chrono::steady_clock::now();
  // Look down from above the highest and below the lowest point of the model.
  double top = -INFINITY, bottom = INFINITY;
  for (const auto& v : mesh.vertices) {
    const double h = frame.geodetic_from_local(v).h_m;
    top = std::max(top, h);
    bottom = std::min(bottom, h);
  }
  const double margin = std::max(1.0, 0.1 * (top - bottom));
  const sensor::OrthoSensor camera(grid, frame, top + margin, bottom - margin);
  Products out;
  out.dsm = Image<float>(grid.width, grid.height, 1, NAN);
  out.ids = Image<std::uint32_t>(grid.width, grid.height, 1, 0);
  if (source) out.ortho = Image<float>(grid.width, grid.height, 1, NAN);
  std::atomic<std::size_t> seen{0}, hidden{0};
  const auto [lo, hi] = mesh.bounds();
  const double tolerance = 1e-3 * (hi - lo).norm();  // a point seen by the source lies this close to its first hit
  tbb::parallel_for(0, grid.height, [&](int j) {
    for (int i = 0; i < grid.width; ++i) {
      const auto ray = camera.ray({i + 0.5, j + 0.5});
      if (!ray) continue;
      const auto hit = scene.intersect(ray->origin, ray->direction);
      if (!hit) continue;
      const Eigen::Vector3d x = ray->origin + hit->distance * ray->direction;
      out.dsm.at(i, j) = float(frame.geodetic_from_local(x).h_m);
      out.ids.at(i, j) = hit->face + 1;
      if (!source) continue;
      const auto pixel = source->sensor->project(x);
      if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() > source->image->width ||
          pixel->y() > source->image->height)
        continue;
      const auto back = source->sensor->ray(*pixel);
      if (!back) continue;
      const auto first = scene.intersect(back->origin, back->direction);
      if (!first || (back->origin + first->distance * back->direction - x).norm() > tolerance) {
        ++hidden;
        continue;
      }
      out.ortho.at(i, j) = bilinear(*source->image, *pixel);
      ++seen;
    }
  });
  out.cells_seen = seen;
  out.cells_hidden = hidden;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace umbra::ortho
