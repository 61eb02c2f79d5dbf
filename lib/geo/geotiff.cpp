#include "geo/geotiff.hpp"

#include <geotiff/xtiffio.h>
#include <tiffio.h>

#include <cmath>
#include <memory>

#include "core/error.hpp"

namespace umbra::geo {

namespace {

struct TiffCloser {
  void operator()(TIFF* t) const { XTIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

TiffHandle open(const std::string& path) {
  TIFFSetWarningHandler(nullptr);  // unknown private tags are normal in products
  TIFFSetErrorHandler(nullptr);    // libtiff would print; the failure is reported below with the file named
  TiffHandle tif(XTIFFOpen(path.c_str(), "r"));
  if (!tif) fail(path, "", "cannot open as TIFF");
  return tif;
}

}  // namespace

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
  std::uint32_t count = 0;
  double* v = nullptr;
  if (!TIFFGetField(tif.get(), TIFFTAG_RPCCOEFFICIENT, &count, &v)) return std::nullopt;
  if (count != 92) fail(path, "RPCCoefficientTag", "expected 92 values, found " + std::to_string(count));
  for (std::uint32_t i = 0; i < count; ++i)
    if (!std::isfinite(v[i])) fail(path, "RPCCoefficientTag", "value " + std::to_string(i) + " is not finite");
  camera::RpcCoefficients rpc;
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
  for (const double s : {rpc.line_scale, rpc.samp_scale, rpc.lat_scale, rpc.lon_scale, rpc.height_scale})
    if (!(std::abs(s) > 0)) fail(path, "RPCCoefficientTag", "a scale is zero");
  return rpc;
}

}  // namespace umbra::geo
