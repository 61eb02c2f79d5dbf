#include "geo/geotiff.hpp"

#include <geotiff/geo_normalize.h>
#include <geotiff/geotiffio.h>
#include <geotiff/xtiffio.h>
#include <tiffio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <memory>
#include <type_traits>

#include "core/error.hpp"
#include "core/input_files.hpp"
#include "io/tiff_writer.hpp"

namespace umbra::geo {

namespace {

struct TiffCloser {
  void operator()(TIFF* t) const { XTIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

constexpr ttag_t kGdalNoData = 42113;
constexpr ttag_t kGdalMetadata = 42112;

// libtiff does not know GDAL's nodata and RPC tags; register them once (chained to libgeotiff's own extender).
TIFFExtendProc previous_extender = nullptr;
void extend_tags(TIFF* tif) {
  // Both as GDAL declares them: the RPC tag has a 16-bit count of doubles.
  static const TIFFFieldInfo fields[] = {
      {kGdalNoData, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDALNoDataValue")},
      {kGdalMetadata, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDALMetadata")},
      {TIFFTAG_RPCCOEFFICIENT, TIFF_VARIABLE, TIFF_VARIABLE, TIFF_DOUBLE, FIELD_CUSTOM, 1, 1,
       const_cast<char*>("RPCCoefficientTag")}};
  TIFFMergeFieldInfo(tif, fields, 3);
  if (previous_extender) previous_extender(tif);
}
void register_tags() {
  static const bool once = [] {
    previous_extender = TIFFSetTagExtender(extend_tags);
    return true;
  }();
  (void)once;
}

TiffHandle open(const std::string& path) {
  open_input(path, "a TIFF");
  register_tags();
  TIFFSetWarningHandler(nullptr);  // unknown private tags are normal in products
  TIFFSetErrorHandler(nullptr);    // libtiff would print; the failure is reported below with the file named
  TiffHandle tif(XTIFFOpen(path.c_str(), "r"));
  if (!tif) fail(path, "", "cannot open as TIFF");
  return tif;
}

// Writes a float32 or uint32 image (1 to 16 bands, non-finite floats as `nodata`) with GDAL's nodata tag and
// whatever tags `tag` sets (io/tiff_writer: atomic, deflate, MINISBLACK with unspecified extra samples).
template <typename T, typename Tag>
void write_float_tiff(const std::string& path, const Image<T>& image, double nodata, Tag tag) {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, std::uint32_t>);
  if (image.channels < 1 || image.channels > 16) fail(path, "", "GeoTIFF output takes 1 to 16 bands");
  register_tags();
  XTIFFInitialize();  // libgeotiff's own tags (tie points, pixel scale, keys) for the plain TIFFOpen below
  io::TiffOptions options;
  options.non_finite_as = nodata;
  options.extra_tags = [&](TIFF* tif) {
    char nodata_text[64];
    std::snprintf(nodata_text, sizeof nodata_text, "%.17g", nodata);
    TIFFSetField(tif, kGdalNoData, nodata_text);
    tag(tif);
  };
  io::write_tiff(path, image, options);
}

template <typename T>
void write_geotiff_of(const std::string& path, const Image<T>& image, const MapGrid& grid, double nodata) {
  if (grid.width != image.width || grid.height != image.height) fail(path, "", "grid and image sizes differ");
  // The DSM reader's bound on cells (dsm/dsm_raster.cpp), about a metre per 1/111,320 degree where geographic.
  const double cell_m = grid.crs.kind == Crs::Kind::Utm ? grid.cell : grid.cell * 111320;
  if (!(cell_m >= 1e-3 && cell_m <= 1e5)) fail(path, "", "cells of " + shown(cell_m) + " m; expected 1 mm to 100 km");
  write_float_tiff(path, image, nodata, [&](TIFF* tif) {
    const double tie[6] = {0, 0, 0, grid.x0, grid.y0, 0};
    const double scale[3] = {grid.cell, grid.cell, 0};
    TIFFSetField(tif, TIFFTAG_GEOTIEPOINTS, 6, tie);
    TIFFSetField(tif, TIFFTAG_GEOPIXELSCALE, 3, scale);
    GTIF* gtif = GTIFNew(tif);
    if (!gtif) fail(path, "", "libgeotiff could not attach its keys");
    const bool projected = grid.crs.kind == Crs::Kind::Utm;
    GTIFKeySet(gtif, GTModelTypeGeoKey, TYPE_SHORT, 1, projected ? ModelTypeProjected : ModelTypeGeographic);
    GTIFKeySet(gtif, GTRasterTypeGeoKey, TYPE_SHORT, 1, RasterPixelIsArea);
    if (projected) {
      GTIFKeySet(gtif, ProjectedCSTypeGeoKey, TYPE_SHORT, 1, grid.crs.epsg());
      GTIFKeySet(gtif, ProjLinearUnitsGeoKey, TYPE_SHORT, 1, Linear_Meter);
    } else {
      GTIFKeySet(gtif, GeographicTypeGeoKey, TYPE_SHORT, 1, GCS_WGS_84);
      GTIFKeySet(gtif, GeogAngularUnitsGeoKey, TYPE_SHORT, 1, Angular_Degree);
    }
    GTIFKeySet(gtif, GTCitationGeoKey, TYPE_ASCII, 0, grid.crs.name().c_str());
    GTIFWriteKeys(gtif);
    GTIFFree(gtif);
  });
}

}  // namespace

void write_geotiff(const std::string& path, const Image<float>& image, const MapGrid& grid, double nodata) {
  write_geotiff_of(path, image, grid, nodata);
}

void write_geotiff(const std::string& path, const Image<std::uint32_t>& image, const MapGrid& grid) {
  write_geotiff_of(path, image, grid, 0);
}

void write_rpc_tiff(const std::string& path, const Image<float>& image, const camera::RpcCoefficients& rpc,
                    double nodata) {
  write_float_tiff(path, image, nodata, [&](TIFF* tif) {
    double v[92] = {rpc.bias_stated() ? rpc.err_bias_m : -1, rpc.err_rand_m > 0 ? rpc.err_rand_m : -1, rpc.line_off, rpc.samp_off, rpc.lat_off, rpc.lon_off, rpc.height_off, rpc.line_scale,
                    rpc.samp_scale, rpc.lat_scale, rpc.lon_scale, rpc.height_scale};
    for (int i = 0; i < 20; ++i) {
      v[12 + i] = rpc.line_num[std::size_t(i)];
      v[32 + i] = rpc.line_den[std::size_t(i)];
      v[52 + i] = rpc.samp_num[std::size_t(i)];
      v[72 + i] = rpc.samp_den[std::size_t(i)];
    }
    TIFFSetField(tif, TIFFTAG_RPCCOEFFICIENT, std::uint16_t(92), v);
  });
}

Eigen::Vector2d sensor_crop_offset(const std::string& path) {
  const auto tif = open(path);
  std::uint16_t count = 0;
  double* values = nullptr;
  if (TIFFGetField(tif.get(), TIFFTAG_GEOTRANSMATRIX, &count, &values) && count >= 16) {
    const double a = values[0], b = values[1], d = values[3], e = values[4], f = values[5], h = values[7];
    if (std::abs(a - 1) > 1e-9 || std::abs(f - 1) > 1e-9 || std::abs(b) > 1e-9 || std::abs(e) > 1e-9)
      fail(path, "ModelTransformation", "expected a unit-scale translation (a crop of a sensor product), found scale " +
                                            std::to_string(a) + ", " + std::to_string(f));
    return {d, h};
  }
  double* ties = nullptr;
  double* scale = nullptr;
  std::uint16_t tie_count = 0, scale_count = 0;
  if (TIFFGetField(tif.get(), TIFFTAG_GEOTIEPOINTS, &tie_count, &ties) && tie_count >= 6 &&
      TIFFGetField(tif.get(), TIFFTAG_GEOPIXELSCALE, &scale_count, &scale) && scale_count >= 2) {
    if (std::abs(scale[0] - 1) > 1e-9 || std::abs(scale[1] - 1) > 1e-9)
      fail(path, "ModelPixelScale", "expected 1 (a crop of a sensor product)");
    // GeoTIFF's pixel scale maps rows downward in model y; sensor crops keep rows as rows.
    return {ties[3] - ties[0], ties[4] + ties[1]};
  }
  fail(path, "ModelTransformation", "the TIFF has no ModelTransformation or tie point: where is the crop in its product?");
}

std::optional<camera::RpcCoefficients> read_tiff_rpc(const std::string& path) {
  const auto tif = open(path);
  std::uint16_t count = 0;
  double* v = nullptr;
  if (!TIFFGetField(tif.get(), TIFFTAG_RPCCOEFFICIENT, &count, &v)) return std::nullopt;
  if (count != 92) fail(path, "RPCCoefficientTag", "expected 92 values, found " + std::to_string(count));
  for (std::uint32_t i = 0; i < count; ++i)
    if (!std::isfinite(v[i])) fail(path, "RPCCoefficientTag", "value " + std::to_string(i) + " is not finite");
  camera::RpcCoefficients rpc;
  rpc.err_bias_m = v[0];
  rpc.err_rand_m = v[1];
  rpc.line_off = v[2];
  rpc.samp_off = v[3];
  rpc.lat_off = v[4];
  rpc.lon_off = v[5];
  rpc.height_off = v[6];
  rpc.line_scale = v[7];
  rpc.samp_scale = v[8];
  rpc.lat_scale = v[9];
  rpc.lon_scale = v[10];
  rpc.height_scale = v[11];
  for (int i = 0; i < 20; ++i) {
    rpc.line_num[std::size_t(i)] = v[12 + i];
    rpc.line_den[std::size_t(i)] = v[32 + i];
    rpc.samp_num[std::size_t(i)] = v[52 + i];
    rpc.samp_den[std::size_t(i)] = v[72 + i];
  }
  camera::check_rpc(rpc, path + " (RPCCoefficientTag)");
  return rpc;
}

namespace {

Crs crs_of(const std::string& path, GTIF* gtif) {
  unsigned short model = 0, code = 0;
  if (GTIFKeyGet(gtif, GTModelTypeGeoKey, &model, 0, 1) != 1) fail(path, "GTModelTypeGeoKey", "missing: not a GeoTIFF");
  if (model == ModelTypeGeographic) {
    if (GTIFKeyGet(gtif, GeographicTypeGeoKey, &code, 0, 1) == 1 && code != GCS_WGS_84)
      fail(path, "GeographicTypeGeoKey", "expected WGS 84 (4326), found " + std::to_string(code));
    return Crs::geographic();
  }
  if (model != ModelTypeProjected) fail(path, "GTModelTypeGeoKey", "expected projected or geographic");
  if (GTIFKeyGet(gtif, ProjectedCSTypeGeoKey, &code, 0, 1) != 1) fail(path, "ProjectedCSTypeGeoKey", "missing");
  if (code > 32600 && code <= 32660) return Crs::utm(code - 32600, true);
  if (code > 32700 && code <= 32760) return Crs::utm(code - 32700, false);
  fail(path, "ProjectedCSTypeGeoKey", "expected WGS 84 / UTM (EPSG 326zz or 327zz), found " + std::to_string(code));
}

}  // namespace

GeoRasterInfo read_geotiff_info(const std::string& path) {
  const auto tif = open(path);
  GeoRasterInfo info;
  std::uint32_t width = 0, height = 0;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height);
  info.grid.width = int(width);
  info.grid.height = int(height);
  std::uint16_t matrix_count = 0;
  double* matrix = nullptr;
  if (TIFFGetField(tif.get(), TIFFTAG_GEOTRANSMATRIX, &matrix_count, &matrix))
    fail(path, "ModelTransformation", "a transformed raster; umbra reads north-up grids (tie point and pixel scale)");
  double* ties = nullptr;
  double* scale = nullptr;
  std::uint16_t tie_count = 0, scale_count = 0;
  if (!TIFFGetField(tif.get(), TIFFTAG_GEOTIEPOINTS, &tie_count, &ties) || tie_count < 6)
    fail(path, "ModelTiepoint", "missing: where does the raster lie?");
  if (!TIFFGetField(tif.get(), TIFFTAG_GEOPIXELSCALE, &scale_count, &scale) || scale_count < 2)
    fail(path, "ModelPixelScale", "missing");
  if (!(scale[0] > 0) || std::abs(scale[0] - scale[1]) > 1e-9 * scale[0])
    fail(path, "ModelPixelScale", "expected square cells, found " + std::to_string(scale[0]) + " x " + std::to_string(scale[1]));
  info.grid.cell = scale[0];
  info.grid.x0 = ties[3] - ties[0] * scale[0];
  info.grid.y0 = ties[4] + ties[1] * scale[1];
  GTIF* gtif = GTIFNew(tif.get());
  if (!gtif) fail(path, "", "libgeotiff cannot read its keys");
  try {
    info.grid.crs = crs_of(path, gtif);
    unsigned short raster = RasterPixelIsArea;
    GTIFKeyGet(gtif, GTRasterTypeGeoKey, &raster, 0, 1);
    if (raster == RasterPixelIsPoint) {  // tie point on the first cell's centre
      info.grid.x0 -= 0.5 * info.grid.cell;
      info.grid.y0 += 0.5 * info.grid.cell;
    }
    unsigned short vertical = 0;
    if (GTIFKeyGet(gtif, VerticalCSTypeGeoKey, &vertical, 0, 1) == 1) info.vertical_cs = vertical;
  } catch (...) {
    GTIFFree(gtif);
    throw;
  }
  GTIFFree(gtif);
  char* nodata = nullptr;
  if (TIFFGetField(tif.get(), kGdalNoData, &nodata) && nodata) info.nodata = std::strtod(nodata, nullptr);
  return info;
}

namespace {

std::string xml_unescaped(std::string text) {
  static const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}, {"&amp;", "&"}};
  for (const auto& [entity, plain] : entities)
    for (std::size_t at = text.find(entity); at != std::string::npos; at = text.find(entity, at + 1))
      text.replace(at, std::strlen(entity), plain);
  return text;
}

}  // namespace

std::map<std::string, std::string> read_gdal_metadata(const std::string& path) {
  const auto tif = open(path);
  char* xml = nullptr;
  std::map<std::string, std::string> items;
  if (!TIFFGetField(tif.get(), kGdalMetadata, &xml) || !xml) return items;
  // <Item name="IMAGING_DATE" [domain="..."] [sample="0"] [role="..."]>2013-02-08</Item>; the first of a name wins.
  static const std::regex item(R"re(<Item\s+name="([^"]*)"[^>]*>([^<]*)</Item>)re");
  const std::string text(xml);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator(); ++it)
    items.emplace(xml_unescaped((*it)[1].str()), xml_unescaped((*it)[2].str()));
  return items;
}

}  // namespace umbra::geo
