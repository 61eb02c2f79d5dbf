#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "geo/frame.hpp"

using namespace umbra;

TEST_CASE("ENU frame: geodetic <-> local <-> ECEF round trips", "[geo]") {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60.0});
  const Eigen::Vector3d x(120.5, -80.25, 138.5);
  const auto g = frame.geodetic_from_local(x);
  CHECK((frame.local_from_geodetic(g) - x).norm() < 1e-6);
  CHECK((frame.local_from_ecef(frame.ecef_from_local(x)) - x).norm() < 1e-6);
  // Up is up: 100 m above the origin is 100 m higher on the ellipsoid.
  CHECK(frame.geodetic_from_local({0, 0, 100}).h_m == Approx(160.0).margin(1e-6));
  CHECK(frame.geodetic_from_local({0, 1000, 0}).lat_deg > 29.97917);
  CHECK(frame.geodetic_from_local({1000, 0, 0}).lon_deg > 31.13417);
}

TEST_CASE("frames at the poles and on the antimeridian are valid", "[geo]") {
  for (const geo::Geodetic& origin : {geo::Geodetic{90, 0, 0}, geo::Geodetic{-90, 45, 10}, geo::Geodetic{10, 180, 0}, geo::Geodetic{10, -180, 0}}) {
    const auto frame = geo::Frame::enu(origin);
    const Eigen::Vector3d x(500, 500, 20);
    CHECK((frame.local_from_geodetic(frame.geodetic_from_local(x)) - x).norm() < 1e-6);
  }
}

TEST_CASE("frame files: JSON round trip and clear errors", "[geo]") {
  const auto local = geo::Frame::local({0, -1, 0});
  const auto back = geo::Frame::from_json(local.to_json(), "f.json");
  CHECK(back.kind() == geo::Frame::Kind::Local);
  CHECK((back.up() - Eigen::Vector3d(0, -1, 0)).norm() < 1e-15);
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "enu"}, {"origin", {{"lat", 95}, {"lon", 0}, {"h", 0}}}}, "f.json"),
                    Catch::Contains("f.json") && Catch::Contains("origin.lat"));
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "utm"}}, "f.json"), Catch::Contains("type"));
  CHECK_THROWS_WITH(local.ecef_from_local({0, 0, 0}), Catch::Contains("not georeferenced"));
}

#include <tiffio.h>

#include "geo/geotiff.hpp"
#include "test_data.hpp"

TEST_CASE("GeoTIFF: the Giza crops' offsets in their products; no RPC tag in them", "[geo][data]") {
  REQUIRE_DATA("giza/img1.tif");
  const Eigen::Vector2d one = umbra::geo::sensor_crop_offset(data_path("giza/img1.tif"));
  const Eigen::Vector2d two = umbra::geo::sensor_crop_offset(data_path("giza/img2.tif"));
  CHECK(one == Eigen::Vector2d(20500, 5000));  // gdalinfo: Origin = (20500, 5000)
  CHECK(two == Eigen::Vector2d(20501, 5476));
  CHECK_FALSE(umbra::geo::read_tiff_rpc(data_path("giza/img1.tif")));
}

TEST_CASE("GeoTIFF: a TIFF without georeferencing is a clear error", "[geo]") {
  const auto dir = scratch_dir("geotiff_plain");
  const std::string plain = (dir / "plain.tif").string();
  {
    TIFF* t = TIFFOpen(plain.c_str(), "w");
    REQUIRE(t);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 4);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, 1);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
    unsigned char row[4] = {1, 2, 3, 4};
    TIFFWriteScanline(t, row, 0, 0);
    TIFFClose(t);
  }
  CHECK_THROWS_WITH(umbra::geo::sensor_crop_offset(plain), Catch::Contains("plain.tif") && Catch::Contains("ModelTransformation"));
  CHECK_FALSE(umbra::geo::read_tiff_rpc(plain));
  CHECK_THROWS_WITH(umbra::geo::sensor_crop_offset((dir / "none.tif").string()), Catch::Contains("none.tif"));
}
