#include "dsm/dsm_raster.hpp"

#include <cmath>

#include "core/error.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"

namespace umbra::dsm {

namespace {

// GeoTIFF vertical CS codes that mean heights above the WGS84 ellipsoid.
bool ellipsoidal(int code) { return code == 5030 || code == 4979 || code == 4326 || code == 32767; }

}  // namespace

double DsmRaster::cell_metres() const {
  if (grid.crs.kind == geo::Crs::Kind::Utm) return grid.cell;
  const double lat = (grid.y0 - 0.5 * grid.height * grid.cell) * M_PI / 180;
  // Metres per degree of latitude on WGS84 (first terms of the meridian arc), enough for a default step.
  return grid.cell * (111132.954 - 559.822 * std::cos(2 * lat) + 1.175 * std::cos(4 * lat));
}

DsmRaster read_dsm(const std::string& path, const DsmReadOptions& options) {
  const geo::GeoRasterInfo info = geo::read_geotiff_info(path);
  const auto& geoid_undulation = options.geoid_undulation;
  const std::optional<double> nodata = info.nodata, named = options.nodata;
  DsmRaster dsm;
  dsm.grid = info.grid;
  dsm.vertical_cs = info.vertical_cs;
  // A surface model's cells are centimetres to kilometres; a millimetre or less is a unit mistake (a 1e-9 m grid
  // made a mesh of a nanometre square), and the same holds for the cells the DSM tools write.
  if (!(dsm.cell_metres() >= 1e-3) || !(dsm.cell_metres() <= 1e5))
    fail(path, "ModelPixelScale", "cells of " + shown(dsm.cell_metres()) + " m; expected 1 mm to 100 km");
  if (info.vertical_cs && !ellipsoidal(*info.vertical_cs) && !geoid_undulation)
    fail(path, "VerticalCSTypeGeoKey",
         "heights above a geoid (EPSG " + std::to_string(*info.vertical_cs) +
             "); umbra works in heights above the WGS84 ellipsoid: give --geoid-undulation N (the geoid's height "
             "above the ellipsoid over the area, e.g. from GeographicLib's GeoidEval)");
  if (geoid_undulation && !std::isfinite(*geoid_undulation))
    fail(path, "", "the geoid undulation must be a finite number of metres");
  dsm.geoid_undulation = geoid_undulation.value_or(0);
  dsm.heights = io::read_image_values(path);
  if (dsm.heights.width != dsm.grid.width || dsm.heights.height != dsm.grid.height)
    fail(path, "", "the pixels and the GeoTIFF tags disagree on the size");
  if (dsm.heights.channels != 1)
    fail(path, "SamplesPerPixel", "expected one band of heights, found " + std::to_string(dsm.heights.channels));
  for (std::size_t k = 0; k < dsm.heights.pixels.size(); ++k) {
    float& h = dsm.heights.pixels[k];
    if (!std::isfinite(h) || (nodata && h == float(*nodata)) || (named && h == float(*named))) {
      h = NAN;
      ++dsm.nodata_cells;
      continue;
    }
    if (h < -1000 || h > 10000)
      fail(path, "cell (" + std::to_string(k % std::size_t(dsm.grid.width)) + ", " +
                     std::to_string(k / std::size_t(dsm.grid.width)) + ")",
           "height " + shown(h) + " m is no height on Earth: is it a nodata value? (give --nodata " + shown(h) + ")");
    h = float(h + dsm.geoid_undulation);
  }
  if (dsm.nodata_cells == dsm.heights.pixels.size())
    fail(path, "", "no cell has a height (all are nodata" + (nodata ? " = " + shown(*nodata) : "") + ")");
  return dsm;
}

}  // namespace umbra::dsm
