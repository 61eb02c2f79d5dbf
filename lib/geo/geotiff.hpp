#pragma once
// GeoTIFF tags of an image (libtiff + libgeotiff): where a raster lies in its model space, and the RPC that a
// satellite product carries (TIFFTAG_RPCCOEFFICIENT, 50844, GDAL's layout).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>

#include "camera/rpc.hpp"
#include "geo/crs.hpp"
#include "core/image.hpp"

namespace umbra::geo {

// A crop of a sensor-geometry product: its ModelTransformation (or tie point with pixel scale 1) is a pure
// translation, whose value is the column and row of the crop's upper-left corner in the full product.
// Throws umbra::Error naming the file when there is no such tag or the transform scales or rotates.
Eigen::Vector2d sensor_crop_offset(const std::string& tiff_path);

// The RPC stored in the TIFF, or nothing when the tag is absent; throws on a tag of the wrong length or with
// non-finite values.
std::optional<camera::RpcCoefficients> read_tiff_rpc(const std::string& tiff_path);

// A single-band float32 GeoTIFF: north-up grid in its CRS (EPSG code, tie point, pixel scale, pixel-is-area),
// nodata written as GDAL's GDAL_NODATA tag. Atomic: nothing is left behind on failure.
void write_geotiff(const std::string& path, const Image<float>& image, const MapGrid& grid, double nodata);
// Integer codes (object id + 1, 0 none: nodata 0), exact past float's 2^24.
void write_geotiff(const std::string& path, const Image<std::uint32_t>& image, const MapGrid& grid);

// Where a north-up GeoTIFF lies: its grid (UTM WGS84 by EPSG 326zz/327zz, or geographic WGS84) and its
// GDAL_NODATA value. Throws umbra::Error naming the file and the tag when it is not such a raster (rotated,
// another CRS, no tie point or pixel scale).
struct GeoRasterInfo {
  MapGrid grid;
  std::optional<double> nodata;
  std::optional<int> vertical_cs;  // VerticalCSTypeGeoKey when present (5030: the WGS84 ellipsoid; 5773: EGM96)
};
GeoRasterInfo read_geotiff_info(const std::string& path);

// The items of GDAL's metadata tag (TIFFTAG 42112, the XML GDAL writes: a product's DIMAP or IMAGERY fields such
// as IMAGING_DATE, ACQUISITIONDATETIME), by name; empty when the tag is absent.
std::map<std::string, std::string> read_gdal_metadata(const std::string& tiff_path);

// A float32 image in sensor geometry that keeps its RPC (RPCCoefficientTag, GDAL's layout), so GIS tools can
// orthorectify it; `rpc` must already refer to this image's pixels (no crop offset left).
void write_rpc_tiff(const std::string& path, const Image<float>& image, const camera::RpcCoefficients& rpc,
                    double nodata);

}  // namespace umbra::geo
