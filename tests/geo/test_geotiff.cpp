#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <tiffio.h>

#include "core/error.hpp"
#include "geo/crs.hpp"
#include "geo/geotiff.hpp"
#include "test_data.hpp"

using namespace umbra;

namespace {

// What GIS tools see: gdalinfo's JSON (gdal-bin is a declared dependency).
nlohmann::json gdalinfo(const std::string& path) {
  const std::string command = "gdalinfo -json '" + path + "' 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::string text;
  char buffer[4096];
  while (std::size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  REQUIRE(pclose(pipe) == 0);
  return nlohmann::json::parse(text);
}

}  // namespace

TEST_CASE("CRS: UTM zones, hemispheres and round trips", "[geo]") {
  const auto giza = geo::Crs::utm_for({29.97917, 31.13417, 60});
  CHECK(giza.zone == 36);
  CHECK(giza.north);
  CHECK(giza.epsg() == 32636);
  // On a zone's central meridian at the equator: false easting, zero northing.
  const auto centre = geo::Crs::utm(36, true).from_geodetic({0, 33, 0});
  CHECK(centre.x() == Approx(500000).margin(1e-6));
  CHECK(centre.y() == Approx(0).margin(1e-6));
  // A southern grid keeps its false northing north of the equator, so a grid crossing it stays continuous.
  const auto south = geo::Crs::utm(36, false);
  CHECK(south.from_geodetic({-0.001, 33, 0}).y() == Approx(1e7 - 110.574).margin(0.01));
  CHECK(south.from_geodetic({0.001, 33, 0}).y() == Approx(1e7 + 110.574).margin(0.01));
  for (const geo::Geodetic g : {geo::Geodetic{29.97917, 31.13417, 60}, geo::Geodetic{-33.9, 18.4, 5}, geo::Geodetic{48.7772, 2.2954, 80}}) {
    const auto crs = geo::Crs::utm_for(g);
    const auto back = crs.to_geodetic(crs.from_geodetic(g), g.h_m);
    CHECK(back.lat_deg == Approx(g.lat_deg).margin(1e-10));
    CHECK(back.lon_deg == Approx(g.lon_deg).margin(1e-10));
  }
  CHECK_THROWS_WITH(geo::Crs::utm_for({89.5, 10, 0}), Catch::Contains("UPS"));
  CHECK_THROWS_AS(geo::Crs::utm(61, true), Error);
}

TEST_CASE("GeoTIFF output: gdalinfo reads the CRS, geotransform, corners and nodata", "[geo]") {
  const auto dir = scratch_dir("geotiff_out");
  Image<float> image(40, 30, 1, 5.f);
  image.at(3, 4) = NAN;
  geo::MapGrid grid;
  grid.crs = geo::Crs::utm(36, true);
  grid.x0 = 319637.5;
  grid.y0 = 3318299.5;
  grid.cell = 0.5;
  grid.width = 40;
  grid.height = 30;
  const std::string utm = (dir / "utm.tif").string();
  geo::write_geotiff(utm, image, grid, -9999);
  const auto info = gdalinfo(utm);
  CHECK(info["coordinateSystem"]["wkt"].get<std::string>().find("UTM zone 36N") != std::string::npos);
  const auto gt = info["geoTransform"];
  CHECK(gt[0].get<double>() == 319637.5);
  CHECK(gt[1].get<double>() == 0.5);
  CHECK(gt[3].get<double>() == 3318299.5);
  CHECK(gt[5].get<double>() == -0.5);
  CHECK(info["cornerCoordinates"]["lowerRight"][0].get<double>() == Approx(319657.5));
  CHECK(info["cornerCoordinates"]["lowerRight"][1].get<double>() == Approx(3318284.5));
  CHECK(info["bands"][0]["noDataValue"].get<double>() == -9999);
  CHECK(info["bands"][0]["type"] == "Float32");
  const auto back = geo::read_geotiff_info(utm);  // what umbra-eval-dsm and umbra-triangulate --like read
  CHECK(back.grid.crs.epsg() == 32636);
  CHECK(back.grid.x0 == 319637.5);
  CHECK(back.grid.y0 == 3318299.5);
  CHECK(back.grid.cell == 0.5);
  CHECK(back.grid.width == 40);
  CHECK(back.grid.height == 30);
  CHECK(back.nodata == -9999);
  // GDAL's own UTM south output, pixel-is-point: the grid is still the cells' corners.
  const std::string south = (dir / "south.tif").string();
  REQUIRE(std::system(("gdal_translate -q -a_srs EPSG:32736 -a_ullr 500000 7000000 500020 6999985 -mo AREA_OR_POINT=Point " +
                       utm + " " + south).c_str()) == 0);
  const auto s = geo::read_geotiff_info(south);
  CHECK(s.grid.crs.epsg() == 32736);
  CHECK(s.grid.x0 == Approx(500000));
  CHECK(s.grid.y0 == Approx(7000000));

  grid.crs = geo::Crs::geographic();
  grid.x0 = 31.13;
  grid.y0 = 29.98;
  grid.cell = 1e-5;
  const std::string geographic = (dir / "geographic.tif").string();
  geo::write_geotiff(geographic, image, grid, -1);
  const auto ginfo = gdalinfo(geographic);
  CHECK(ginfo["coordinateSystem"]["wkt"].get<std::string>().find("WGS 84") != std::string::npos);
  CHECK(ginfo["coordinateSystem"]["wkt"].get<std::string>().find("UTM") == std::string::npos);
  CHECK(ginfo["geoTransform"][0].get<double>() == Approx(31.13));
  CHECK(ginfo["geoTransform"][5].get<double>() == Approx(-1e-5));
  CHECK(ginfo["bands"][0]["noDataValue"].get<double>() == -1);
  CHECK(geo::read_geotiff_info(geographic).grid.crs.epsg() == 4326);
}

TEST_CASE("RPC TIFF output keeps the RPC for GIS tools and for umbra", "[geo]") {
  const auto dir = scratch_dir("geotiff_rpc");
  camera::RpcCoefficients rpc;
  rpc.line_off = 400;
  rpc.samp_off = 397;
  rpc.lat_off = 29.97;
  rpc.lon_off = 31.13;
  rpc.height_off = 140;
  rpc.line_scale = 6821.5;
  rpc.samp_scale = 19999.5;
  rpc.lat_scale = 0.05;
  rpc.lon_scale = 0.12;
  rpc.height_scale = 130;
  rpc.err_bias_m = 3.5;  // the stated errors GDAL calls ERR_BIAS and ERR_RAND
  rpc.err_rand_m = 0.25;
  for (int i = 0; i < 20; ++i) {
    rpc.line_num[std::size_t(i)] = 0.01 * i - 0.1;
    rpc.samp_num[std::size_t(i)] = -0.02 * i + 0.3;
    rpc.line_den[std::size_t(i)] = i == 0 ? 1 : 1e-4 * i;
    rpc.samp_den[std::size_t(i)] = i == 0 ? 1 : -1e-4 * i;
  }
  const std::string path = (dir / "rpc.tif").string();
  geo::write_rpc_tiff(path, Image<float>(16, 8, 1, 1.f), rpc, -9999);
  const auto back = geo::read_tiff_rpc(path);
  REQUIRE(back);
  CHECK(back->line_off == rpc.line_off);
  CHECK(back->lon_scale == rpc.lon_scale);
  CHECK(back->samp_den == rpc.samp_den);
  CHECK(back->line_num == rpc.line_num);
  const auto info = gdalinfo(path);
  REQUIRE(info["metadata"].contains("RPC"));
  CHECK(std::stod(info["metadata"]["RPC"]["LINE_OFF"].get<std::string>()) == Approx(400));
  CHECK(std::stod(info["metadata"]["RPC"]["HEIGHT_SCALE"].get<std::string>()) == Approx(130));
  CHECK(back->err_bias_m == 3.5);
  CHECK(back->err_rand_m == 0.25);
  CHECK(std::stod(info["metadata"]["RPC"]["ERR_BIAS"].get<std::string>()) == Approx(3.5));
  // Unknown stays unknown: GDAL's -1.
  rpc.err_bias_m = 0;
  geo::write_rpc_tiff(path, Image<float>(16, 8, 1, 1.f), rpc, -9999);
  CHECK_FALSE(geo::read_tiff_rpc(path)->bias_stated());
  CHECK(std::stod(gdalinfo(path)["metadata"]["RPC"]["ERR_BIAS"].get<std::string>()) == Approx(-1));
}

#include <tiffio.h>

#include "geo/geotiff.hpp"
#include "test_data.hpp"

TEST_CASE("GeoTIFF: the Giza crops' offsets in their products, no RPC tag in them", "[geo][data]") {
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
  CHECK_THROWS_WITH(umbra::geo::read_geotiff_info(plain), Catch::Contains("plain.tif") && Catch::Contains("ModelTiepoint"));
  CHECK_THROWS_WITH(umbra::geo::sensor_crop_offset((dir / "none.tif").string()), Catch::Contains("none.tif"));
}

TEST_CASE("RPC written by umbra: GDAL's own RPC transformer agrees with umbra's projection", "[geo][data]") {
  REQUIRE_DATA("giza/img1.geom");
  // The crop as umbra-import-rpc sees it, an image shift as umbra-register leaves it, written for GIS tools.
  const camera::RpcCamera crop(camera::read_ossim_geom(data_path("giza/img1.geom")), 800, 801,
                               geo::sensor_crop_offset(data_path("giza/img1.tif")));
  const Eigen::Vector2d shift(3.5, -3.8);
  const auto dir = scratch_dir("geotiff_gdal_rpc");
  const std::string path = (dir / "view.tif").string();
  geo::write_rpc_tiff(path, Image<float>(800, 801, 1, 0.f), crop.image_coefficients(shift), -9999);
  for (const camera::GroundPoint g : {camera::GroundPoint{31.13417, 29.97917, 213.5}, camera::GroundPoint{31.1320, 29.9770, 75},
                                      camera::GroundPoint{31.1360, 29.9805, 120}}) {
    const auto ours = crop.project(g);
    REQUIRE(ours);
    char point[128];
    std::snprintf(point, sizeof point, "%.12f %.12f %.6f", g.lon_deg, g.lat_deg, g.height_m);
    const std::string command = "echo '" + std::string(point) + "' | gdaltransform -i -rpc '" + path + "' 2>/dev/null";
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe);
    double x = 0, y = 0;
    REQUIRE(std::fscanf(pipe, "%lf %lf", &x, &y) == 2);
    pclose(pipe);
    // GDAL's raster coordinates put the upper-left pixel's centre at (0.5, 0.5), as umbra does.
    CHECK(x == Approx(ours->pixel.x() + shift.x()).margin(1e-3));
    CHECK(y == Approx(ours->pixel.y() + shift.y()).margin(1e-3));
  }
}
