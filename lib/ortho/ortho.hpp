#pragma once
// Georeferenced products of a model over a map grid: the DSM (height above the ellipsoid of the highest
// surface per cell) and the orthoimage of a real view (each cell's surface point seen in that view, where
// the view's own ray through that pixel meets the model first at that point: no smearing onto hidden ground).
#include <array>
#include <optional>

#include "geo/crs.hpp"
#include "geo/frame.hpp"
#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::ortho {

// A grid covering the mesh's footprint in `crs` with cells of `cell` (units of the CRS), snapped to whole cells.
geo::MapGrid grid_over(const mesh::TriangleMesh& mesh, const geo::Frame& frame, const geo::Crs& crs, double cell);

// A grid over [xmin, xmax] x [ymin, ymax] (bounds = {xmin, ymin, xmax, ymax}, units of `crs`) with cells of
// `cell` from the corner (xmin, ymax); the last column and row reach xmax and ymin or just beyond.
geo::MapGrid grid_from_bounds(const geo::Crs& crs, const std::array<double, 4>& bounds, double cell);

struct Source {
  const sensor::Sensor* sensor;
  const Image<float>* image;  // grey, the view's size
};

struct Products {
  Image<float> dsm;     // NaN where no surface
  Image<float> ortho;   // NaN where no surface or not seen by the source (empty without a source)
  Image<std::uint32_t> ids;  // face + 1 seen from above
  std::size_t cells_seen = 0, cells_hidden = 0;  // by the source
  double seconds = 0;
};

Products render_products(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const geo::Frame& frame,
                         const geo::MapGrid& grid, const std::optional<Source>& source);

}  // namespace umbra::ortho
