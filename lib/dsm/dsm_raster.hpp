#pragma once
// A digital surface model as a GIS user has it: a single-band north-up GeoTIFF of heights in metres (UTM or
// geographic WGS84, any integer or float type), nodata cells marked by GDAL's nodata tag or NaN.
#include <optional>
#include <string>

#include "core/image.hpp"
#include "geo/crs.hpp"

namespace umbra::dsm {

struct DsmRaster {
  geo::MapGrid grid;
  Image<float> heights;  // metres above the WGS84 ellipsoid; NaN where there is no data
  std::size_t nodata_cells = 0;
  std::optional<int> vertical_cs;  // the file's VerticalCSTypeGeoKey, when it has one
  double geoid_undulation = 0;     // added to the file's heights (0 when they are ellipsoidal)

  bool valid(int i, int j) const { return heights.at(i, j) == heights.at(i, j); }
  // The cell size in metres (for a geographic grid, along the meridian at the grid's centre).
  double cell_metres() const;
};

// Reads the DSM. Heights above a geoid (a VerticalCSTypeGeoKey other than the WGS84 ellipsoid's) need
// `geoid_undulation`, the geoid's height above the ellipsoid over the area, which is added to every height;
// without it they are refused, since umbra's frames are ellipsoidal. Throws umbra::Error naming the file and
// the field for anything else that is not such a raster (several bands, no cell with data, non-square cells).
// `nodata` is a nodata value besides the file's GDAL_NODATA tag (for files without one, such as SRTM's -32768). A height
// outside -1 km to 10 km above the ellipsoid that is not the nodata value is refused: it is a nodata value nobody named.
struct DsmReadOptions {
  std::optional<double> geoid_undulation;
  std::optional<double> nodata;
};
DsmRaster read_dsm(const std::string& path, const DsmReadOptions& options);

}  // namespace umbra::dsm
